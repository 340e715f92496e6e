#include "spaces/spaces.h"

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "geometry/rotation.h"
#include "robot/kinematics.h"

namespace lookat::spaces {
namespace {

using robot::Mat3;
using robot::Vec3;
constexpr double kPi = std::numbers::pi;

// The one table of spaces: the paper's seven, then the manipulation-only two.
constexpr std::array<Space, 9> kSpaces = {{
    {"C", 17, Rotation::none, false, Inverse::identity, true, "configuration space: rails, joints, gripper"},
    {"E_E", 13, Rotation::euler, true, Inverse::ee_ik, true, "end-effector space, Euler angles"},
    {"E_Q", 15, Rotation::quaternion, true, Inverse::ee_ik, true, "end-effector space, quaternions"},
    {"E_AA", 15, Rotation::axis_angle, true, Inverse::ee_ik, true, "end-effector space, axis-angle"},
    {"L_E", 10, Rotation::euler, false, Inverse::lookat_ik, true, "look-at space, Euler angles"},
    {"L_Q", 11, Rotation::quaternion, false, Inverse::lookat_ik, true, "look-at space, quaternion"},
    {"L_AA", 11, Rotation::axis_angle, false, Inverse::lookat_ik, true, "look-at space, axis-angle"},
    {"M_C", robot::kArmDofs + 1, Rotation::none, false, Inverse::identity, false,
     "gripper arm only, configuration: rail, joints, gripper (camera parked)"},
    {"M_E", 7, Rotation::euler, false, Inverse::ee_ik, false, "gripper arm only, end effector, Euler angles (camera parked)"},
}};
constexpr size_t kPaperSpaces = 7;

constexpr int kManip = robot::kManipRail;  // first entry of the gripper arm in c

int rotation_size(Rotation r) {
  switch (r) {
    case Rotation::none: return 0;
    case Rotation::euler: return 3;
    case Rotation::quaternion:
    case Rotation::axis_angle: return 4;
  }
  return 0;
}

std::string_view rotation_prefix(Rotation r) {
  switch (r) {
    case Rotation::euler: return "eul";
    case Rotation::quaternion: return "q";
    case Rotation::axis_angle: return "aa";
    case Rotation::none: break;
  }
  return "";
}

std::array<std::string_view, 4> rotation_components(Rotation r) {
  switch (r) {
    case Rotation::euler: return {"roll", "pitch", "yaw", ""};
    case Rotation::quaternion: return {"w", "x", "y", "z"};
    case Rotation::axis_angle: return {"x", "y", "z", "angle"};
    case Rotation::none: break;
  }
  return {};
}

// One named block of a layout, e.g. {"p_v", 3}.
struct Field {
  std::string name;
  int size;
};

std::vector<Field> fields(const Space& s) {
  if (s.rotation == Rotation::none) return {{s.viewpoint_arm ? "c" : "c_m", s.dim}};
  const std::string rot(rotation_prefix(s.rotation));
  const int k = rotation_size(s.rotation);
  std::vector<Field> f = {{"p_m", 3}, {rot + "_m", k}};
  if (s.viewpoint_arm) f.push_back({"p_v", 3});
  if (s.camera_rotation) f.push_back({rot + "_v", k});
  f.push_back({"g", 1});
  return f;
}

void put_rotation(Rotation r, const Mat3& R, Eigen::VectorXd& x, int at) {
  switch (r) {
    case Rotation::euler: x.segment<3>(at) = geometry::euler_from_matrix(R); break;
    case Rotation::quaternion: x.segment<4>(at) = geometry::quat_from_matrix(R); break;
    case Rotation::axis_angle: x.segment<4>(at) = geometry::axis_angle_from_matrix(R); break;
    case Rotation::none: break;
  }
}

// Rotation from a (possibly non-unit) network output; NaN where it has none.
Mat3 get_rotation(Rotation r, const Eigen::VectorXd& x, int at) {
  const Mat3 invalid = Mat3::Constant(std::numeric_limits<double>::quiet_NaN());
  switch (r) {
    case Rotation::euler: return geometry::matrix_from_euler(x.segment<3>(at));
    case Rotation::quaternion: {
      const geometry::Quat q = x.segment<4>(at);
      return q.norm() > 1e-9 ? geometry::matrix_from_quat(q) : invalid;
    }
    case Rotation::axis_angle: return geometry::matrix_from_axis_angle(x.segment<4>(at));
    case Rotation::none: break;
  }
  return invalid;
}

}  // namespace

std::span<const Space> all() { return std::span<const Space>(kSpaces).first(kPaperSpaces); }

std::span<const Space> manipulation_only() { return std::span<const Space>(kSpaces).subspan(kPaperSpaces); }

std::string names_joined() {
  std::string out;
  for (const Space& s : kSpaces) out += (out.empty() ? "" : ", ") + std::string(s.name);
  return out;
}

const Space& by_name(std::string_view name) {
  for (const Space& s : kSpaces) {
    if (s.name == name) return s;
  }
  throw std::invalid_argument("unknown space '" + std::string(name) + "'; choose one of " + names_joined());
}

std::string_view inverse_name(Inverse inverse) {
  switch (inverse) {
    case Inverse::identity: return "identity";
    case Inverse::ee_ik: return "EE IK";
    case Inverse::lookat_ik: return "Look-At IK";
  }
  return "";
}

std::string layout(const Space& space) {
  std::string out;
  for (const Field& f : fields(space)) {
    out += (out.empty() ? "" : " ") + f.name + "(" + std::to_string(f.size) + ")";
  }
  return out;
}

std::vector<std::string> labels(const Space& space) {
  std::vector<std::string> out;
  if (space.rotation == Rotation::none) {
    for (int i = 0; i < robot::kConfigDim; ++i) {
      if (space.viewpoint_arm || i < kManip + robot::kArmDofs || i == robot::kGripper) out.emplace_back(robot::joint_name(i));
    }
    return out;
  }
  const auto rot = rotation_components(space.rotation);
  for (const Field& f : fields(space)) {
    if (f.name == "g") {
      out.push_back("g");
    } else if (f.name.starts_with("p_")) {
      for (const char* axis : {"x", "y", "z"}) out.push_back(f.name + "." + axis);
    } else {
      for (int i = 0; i < f.size; ++i) out.push_back(f.name + "." + std::string(rot[i]));
    }
  }
  return out;
}

Mat3 R_world_mount(const robot::RobotModel& model, robot::Arm arm) {
  return Eigen::AngleAxisd(model.mounts[static_cast<int>(arm)].yaw, Vec3::UnitZ()).toRotationMatrix();
}

Mat3 R_world_frame(const robot::RobotModel& model, robot::Arm arm, RotationFrame frame) {
  return frame == RotationFrame::arm_mount ? R_world_mount(model, arm) : Mat3::Identity();
}

RotationFrame parse_rotation_frame(std::string_view name) {
  for (RotationFrame f : {RotationFrame::world, RotationFrame::arm_mount}) {
    if (name == rotation_frame_name(f)) return f;
  }
  throw std::invalid_argument("unknown rotation frame '" + std::string(name) +
                              "'; frames are arm_mount (each arm's mount frame, the default) and world");
}

bool rotation_frame_matters(const Space& space, const robot::RobotModel& model) {
  const auto turned = [&](robot::Arm arm) { return model.mounts[static_cast<int>(arm)].yaw != 0.0; };
  if (space.rotation == Rotation::none) return false;
  return turned(robot::Arm::manipulation) || (space.camera_rotation && turned(robot::Arm::viewpoint));
}

Eigen::VectorXd encode(const Space& space, const robot::RobotModel& model, const Config& c, RotationFrame frame) {
  if (space.rotation == Rotation::none && space.viewpoint_arm) return c;
  if (space.rotation == Rotation::none) {
    Eigen::VectorXd x(space.dim);
    x << c.segment<robot::kArmDofs>(kManip), c[robot::kGripper];
    return x;
  }
  const robot::Kinematics k = robot::forward_kinematics(model, c);
  const int rk = rotation_size(space.rotation);
  Eigen::VectorXd x(space.dim);
  int at = 0;
  x.segment<3>(at) = k.tcp.p_world;
  at += 3;
  put_rotation(space.rotation, R_world_frame(model, robot::Arm::manipulation, frame).transpose() * k.tcp.R_world, x, at);
  at += rk;
  if (space.viewpoint_arm) {
    x.segment<3>(at) = k.camera.p_world;
    at += 3;
  }
  if (space.camera_rotation) {
    const Mat3 R_world_view = k.camera.R_world * model.R_cam_view;
    put_rotation(space.rotation, R_world_frame(model, robot::Arm::viewpoint, frame).transpose() * R_world_view, x, at);
    at += rk;
  }
  x[at] = c[robot::kGripper];
  return x;
}

namespace {

void require_dimension(const Space& space, const Eigen::VectorXd& x) {
  if (x.size() != space.dim) {
    throw std::invalid_argument("space " + std::string(space.name) + " has " + std::to_string(space.dim) +
                                " dimensions, got a vector of " + std::to_string(x.size()));
  }
}

}  // namespace

Decoded decode(const Space& space, ik::Solver& solver, const Eigen::VectorXd& x, const Config& c_now,
               RotationFrame frame) {
  if (!space.viewpoint_arm) return decode_gripper_arm(space, solver, x, c_now, frame);
  const robot::RobotModel& model = solver.model();
  require_dimension(space, x);
  Decoded out;
  if (space.inverse == Inverse::identity) {
    out.ik.iterations = 0;
    if (!x.allFinite()) {
      out.ik.status = ik::Status::invalid_input;
      out.ik.q = robot::finite_within_limits(model, c_now);
    } else {
      const Config target = x;
      out.ik.q = robot::clamp_to_limits(model, target);
      out.ik.status = robot::within_limits(model, target) ? ik::Status::converged : ik::Status::not_converged;
    }
    out.q = out.ik.q;
    return out;
  }

  const int rk = rotation_size(space.rotation);
  const Vec3 p_m = x.segment<3>(0);
  const Mat3 R_m = R_world_frame(model, robot::Arm::manipulation, frame) * get_rotation(space.rotation, x, 3);
  const Vec3 p_v = x.segment<3>(3 + rk);
  const double g = x[space.dim - 1];
  Config start = c_now;
  if (std::isfinite(g)) start[robot::kGripper] = std::clamp(g, 0.0, model.gripper_max_width);
  if (space.inverse == Inverse::ee_ik) {
    const Mat3 R_world_view = R_world_frame(model, robot::Arm::viewpoint, frame) * get_rotation(space.rotation, x, 6 + rk);
    out.ik = solver.solve(ik::EeTarget{p_m, R_m, p_v, R_world_view * model.R_cam_view.transpose()}, start);
  } else {
    out.ik = solver.solve(ik::LookAtTarget{p_m, R_m, p_v}, start);
  }
  if (!std::isfinite(g) && out.ik.status == ik::Status::converged) out.ik.status = ik::Status::invalid_input;
  out.q = out.ik.q;
  return out;
}

Decoded decode_gripper_arm(const Space& space, ik::Solver& solver, const Eigen::VectorXd& x, const Config& c_now,
                           RotationFrame frame) {
  const robot::RobotModel& model = solver.model();
  const int view = robot::arm_offset(robot::Arm::viewpoint);
  if (space.inverse == Inverse::identity) {
    require_dimension(space, x);
    Eigen::VectorXd full = x;
    if (!space.viewpoint_arm) {  // M_C: the gripper arm's entries, the rest from c_now
      full = robot::finite_within_limits(model, c_now);
      full.segment<robot::kArmDofs>(kManip) = x.head<robot::kArmDofs>();
      full[robot::kGripper] = x[robot::kArmDofs];
    }
    Decoded d = decode(kSpaces.front(), solver, full, c_now);
    d.q.segment<robot::kArmDofs>(view) = robot::finite_within_limits(model, c_now).segment<robot::kArmDofs>(view);
    d.ik.q = d.q;
    return d;
  }
  require_dimension(space, x);
  const double g = x[space.dim - 1];
  Config start = c_now;
  if (std::isfinite(g)) start[robot::kGripper] = std::clamp(g, 0.0, model.gripper_max_width);
  Decoded out;
  const Mat3 R_world_tcp = R_world_frame(model, robot::Arm::manipulation, frame) * get_rotation(space.rotation, x, 3);
  out.ik = solver.solve_gripper_arm(x.segment<3>(0), R_world_tcp, start);
  if (!std::isfinite(g) && out.ik.status == ik::Status::converged) out.ik.status = ik::Status::invalid_input;
  out.q = out.ik.q;
  return out;
}

Bounds bounds(const Space& space, const robot::RobotModel& model) {
  Bounds b{Eigen::VectorXd(space.dim), Eigen::VectorXd(space.dim)};
  if (space.rotation == Rotation::none) {
    b.lower = encode(space, model, model.lower);
    b.upper = encode(space, model, model.upper);
    return b;
  }
  // No point of an arm is farther from its base than the sum of its links.
  double links = 0;
  for (const robot::DhRow& row : model.dh) links += std::hypot(row.a, row.d);
  const auto put_position = [&](int at, robot::Arm arm, double tool) {
    const robot::ArmMount& mount = model.mounts[static_cast<int>(arm)];
    const int rail = robot::arm_offset(arm);
    const double reach = links + tool;
    const Vec3 travel(0.0, std::max(std::abs(model.lower[rail]), std::abs(model.upper[rail])), 0.0);
    b.lower.segment<3>(at) = mount.p_world_base0 - travel - Vec3::Constant(reach);
    b.upper.segment<3>(at) = mount.p_world_base0 + travel + Vec3::Constant(reach);
  };
  const auto put_rotation_bounds = [&](int at) {
    switch (space.rotation) {
      case Rotation::euler:
        b.lower.segment<3>(at) << -kPi, -kPi / 2, -kPi;
        b.upper.segment<3>(at) << kPi, kPi / 2, kPi;
        break;
      case Rotation::quaternion:
        b.lower.segment<4>(at) << 0.0, -1.0, -1.0, -1.0;
        b.upper.segment<4>(at) << 1.0, 1.0, 1.0, 1.0;
        break;
      case Rotation::axis_angle:
        b.lower.segment<4>(at) << -1.0, -1.0, -1.0, 0.0;
        b.upper.segment<4>(at) << 1.0, 1.0, 1.0, kPi;
        break;
      case Rotation::none: break;
    }
  };
  const int rk = rotation_size(space.rotation);
  put_position(0, robot::Arm::manipulation, model.p_flange_tcp.norm());
  put_rotation_bounds(3);
  if (space.viewpoint_arm) put_position(3 + rk, robot::Arm::viewpoint, model.p_flange_cam.norm());
  if (space.camera_rotation) put_rotation_bounds(6 + rk);
  b.lower[space.dim - 1] = 0.0;
  b.upper[space.dim - 1] = model.gripper_max_width;
  return b;
}

}  // namespace lookat::spaces
