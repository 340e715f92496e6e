// Analytic forward kinematics and geometric Jacobians of both arms.
// No heap allocation: everything is fixed-size.
#pragma once

#include "robot/robot_model.h"

namespace lookat::robot {

/// Pose of a frame on one arm and its geometric Jacobian with respect to that
/// arm's 8 joints (rail, J1..J7): rows 0-2 the linear velocity of the frame
/// origin, rows 3-5 the angular velocity, both in the world frame.
struct FramePose {
  Vec3 p_world;
  Mat3 R_world;
  Eigen::Matrix<double, 6, kArmDofs> jacobian;
};

/// The "Data" of the model: FK of the gripper TCP and of the camera.
struct Kinematics {
  FramePose tcp;     ///< manipulation arm TCP; jacobian over c[0..7]
  FramePose camera;  ///< viewpoint camera; jacobian over c[8..15]
};

/// \brief Flange pose of one arm followed by a fixed point in the flange frame.
/// \param[in] q_arm the arm's 8 joint values (rail first)
/// \param[in] p_flange_point the point whose position is returned
/// \param[out] out its pose (flange orientation) and Jacobian
void arm_kinematics(const RobotModel& model, Arm arm, const Eigen::Matrix<double, kArmDofs, 1>& q_arm,
                    const Vec3& p_flange_point, FramePose& out);

/// \brief The TCP's pose and Jacobian (manipulation arm) or the camera's
/// (viewpoint arm), from that arm's 8 joint values alone.
void frame_kinematics(const RobotModel& model, Arm arm, const Eigen::Matrix<double, kArmDofs, 1>& q_arm,
                      FramePose& out);

/// \brief TCP and camera poses and Jacobians for a full configuration c.
void forward_kinematics(const RobotModel& model, const Config& c, Kinematics& out);
Kinematics forward_kinematics(const RobotModel& model, const Config& c);

/// \brief World pose (p, R) of each link frame of one arm: index 0 is DH frame 0
/// (the arm base on its rail carriage), index i the frame after joint i,
/// index 7 the flange. For checks against other kinematics (e.g. MuJoCo).
struct LinkFrames {
  std::array<Vec3, 8> p_world;
  std::array<Mat3, 8> R_world;
};
LinkFrames link_frames(const RobotModel& model, Arm arm, const Eigen::Matrix<double, kArmDofs, 1>& q_arm);

}  // namespace lookat::robot
