#include "robot/robot_model.h"

#include <algorithm>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace lookat::robot {
namespace {

constexpr double kPi = std::numbers::pi;

// xArm7 revolute joint limits (rad), J1..J7.
constexpr std::array<double, 7> kArmLower = {-6.28319, -2.059, -6.28319, -0.19198,
                                             -6.28319, -1.69297, -6.28319};
constexpr std::array<double, 7> kArmUpper = {6.28319, 2.0944, 6.28319, 3.927,
                                             6.28319, 3.14159, 6.28319};
constexpr double kRailTravel = 0.37;  // m, either way from the rail centre

RobotModel make_default_model() {
  RobotModel m{};
  m.dh = {{{0.0, 0.267, -kPi / 2},
           {0.0, 0.0, kPi / 2},
           {0.0525, 0.293, kPi / 2},
           {0.0775, 0.0, kPi / 2},
           {0.0, 0.3425, kPi / 2},
           {0.076, 0.0, -kPi / 2},
           {0.0, 0.097, 0.0}}};
  m.mounts[static_cast<int>(Arm::manipulation)] = {Vec3(-0.45, 0.0, 0.0), 0.0};
  m.mounts[static_cast<int>(Arm::viewpoint)] = {Vec3(0.45, 0.0, 0.0), kPi};
  m.gripper_max_width = 0.085;
  for (Arm arm : {Arm::manipulation, Arm::viewpoint}) {
    const int o = arm_offset(arm);
    m.lower[o] = -kRailTravel;
    m.upper[o] = kRailTravel;
    for (int j = 0; j < 7; ++j) {
      m.lower[o + 1 + j] = kArmLower[j];
      m.upper[o + 1 + j] = kArmUpper[j];
    }
  }
  m.lower[kGripper] = 0.0;
  m.upper[kGripper] = m.gripper_max_width;
  m.p_flange_tcp = Vec3(0.0, 0.0, 0.17);
  m.R_flange_tcp = Eigen::AngleAxisd(kPi, Vec3::UnitX()).toRotationMatrix();
  m.p_flange_cam = Vec3(0.07, 0.0, 0.05);
  m.R_cam_view = m.R_flange_tcp;
  m.camera_fovy_deg = 57.0;
  // Ready pose, open gripper: the Look-At IK solution (to 1e-4 rad) for the TCP
  // pointing down at (-0.05, 0, 0.25) and the camera at (0.3, 0, 0.55) looking
  // at it; the kinematics tests check where it puts both.
  m.home << 0.0, 0.0, -0.2582, 0.0, 0.9567, 0.0, 1.2149, 0.0,  //
      0.0, 0.0, -1.7071, 0.0, 0.4564, 0.0, 1.3013, 0.0,          //
      m.gripper_max_width;
  return m;
}

}  // namespace

const RobotModel& default_model() {
  static const RobotModel model = make_default_model();
  return model;
}

const RobotModel& required(const RobotModel* model, std::string_view who) {
  if (model == nullptr) {
    throw std::invalid_argument(std::string(who) + " has no robot model: set its model (the front ends pass "
                                "robot::default_model())");
  }
  return *model;
}

std::string_view joint_name(int index) {
  static const std::array<std::string, kConfigDim> names = [] {
    std::array<std::string, kConfigDim> n;
    for (auto [o, prefix] : {std::pair{kManipRail, "manip"}, std::pair{kViewRail, "view"}}) {
      n[o] = std::string(prefix) + "_rail";
      for (int j = 1; j <= 7; ++j) n[o + j] = std::string(prefix) + "_j" + std::to_string(j);
    }
    n[kGripper] = "gripper";
    return n;
  }();
  if (index < 0 || index >= kConfigDim) {
    throw std::out_of_range("joint index " + std::to_string(index) + " is not in [0, 17)");
  }
  return names[index];
}

Config step_towards(const Config& c_now, const Config& target, double max_step) {
  Config next = c_now;
  for (int i = 0; i < kSolveDim; ++i) {
    const double limit = (i == kManipRail || i == kViewRail) ? 0.25 * max_step : max_step;
    next[i] += std::clamp(target[i] - c_now[i], -limit, limit);
  }
  return next;
}

Config clamp_to_limits(const RobotModel& model, const Config& c) {
  return c.cwiseMax(model.lower).cwiseMin(model.upper);
}

Config finite_within_limits(const RobotModel& model, const Config& c) {
  Config out = c;
  for (int i = 0; i < kConfigDim; ++i) {
    if (!std::isfinite(out[i])) out[i] = model.home[i];
  }
  return clamp_to_limits(model, out);
}

bool within_limits(const RobotModel& model, const Config& c, double tolerance) {
  return c.allFinite() && (c.array() >= model.lower.array() - tolerance).all() &&
         (c.array() <= model.upper.array() + tolerance).all();
}

}  // namespace lookat::robot
