#include "robot/kinematics.h"

#include <cmath>

namespace lookat::robot {
namespace {

using ArmVector = Eigen::Matrix<double, kArmDofs, 1>;

Mat3 rot_z(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Mat3 R;
  R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return R;
}

Mat3 rot_x(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Mat3 R;
  R << 1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c;
  return R;
}

// Walks the chain; calls visit(i, p_world_frame, R_world_frame) for DH frames
// 0..7 (0: base on the rail carriage, 7: flange) and returns the flange pose.
template <typename Visit>
void walk_chain(const RobotModel& model, Arm arm, const ArmVector& q_arm, Vec3& p, Mat3& R, Visit&& visit) {
  const ArmMount& mount = model.mounts[static_cast<int>(arm)];
  R = rot_z(mount.yaw);
  p = mount.p_world_base0 + Vec3::UnitY() * q_arm[0];
  visit(0, p, R);
  for (int i = 0; i < 7; ++i) {
    const DhRow& row = model.dh[i];
    const Mat3 R_turned = R * rot_z(q_arm[1 + i]);
    p += R_turned * Vec3(row.a, 0.0, row.d);
    R = R_turned * rot_x(row.alpha);
    visit(i + 1, p, R);
  }
}

}  // namespace

void arm_kinematics(const RobotModel& model, Arm arm, const ArmVector& q_arm, const Vec3& p_flange_point,
                    FramePose& out) {
  // Joint i (1..7) turns about z of DH frame i-1, through its origin.
  std::array<Vec3, 7> axis;
  std::array<Vec3, 7> origin;
  Vec3 p_flange;
  Mat3 R_flange;
  walk_chain(model, arm, q_arm, p_flange, R_flange, [&](int i, const Vec3& p, const Mat3& R) {
    if (i < 7) {
      axis[i] = R.col(2);
      origin[i] = p;
    }
  });
  out.R_world = R_flange;
  out.p_world = p_flange + R_flange * p_flange_point;
  out.jacobian.col(0) << Vec3::UnitY(), Vec3::Zero();  // the rail slides along world y
  for (int i = 0; i < 7; ++i) {
    out.jacobian.col(1 + i) << axis[i].cross(out.p_world - origin[i]), axis[i];
  }
}

void frame_kinematics(const RobotModel& model, Arm arm, const ArmVector& q_arm, FramePose& out) {
  if (arm == Arm::manipulation) {
    arm_kinematics(model, arm, q_arm, model.p_flange_tcp, out);
    out.R_world = out.R_world * model.R_flange_tcp;
  } else {
    arm_kinematics(model, arm, q_arm, model.p_flange_cam, out);
  }
}

void forward_kinematics(const RobotModel& model, const Config& c, Kinematics& out) {
  frame_kinematics(model, Arm::manipulation, c.segment<kArmDofs>(kManipRail), out.tcp);
  frame_kinematics(model, Arm::viewpoint, c.segment<kArmDofs>(kViewRail), out.camera);
}

Kinematics forward_kinematics(const RobotModel& model, const Config& c) {
  Kinematics k;
  forward_kinematics(model, c, k);
  return k;
}

LinkFrames link_frames(const RobotModel& model, Arm arm, const ArmVector& q_arm) {
  LinkFrames frames;
  Vec3 p;
  Mat3 R;
  walk_chain(model, arm, q_arm, p, R, [&](int i, const Vec3& pi, const Mat3& Ri) {
    frames.p_world[i] = pi;
    frames.R_world[i] = Ri;
  });
  return frames;
}

}  // namespace lookat::robot
