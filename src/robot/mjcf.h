// The project's own MJCF of the robot, generated from RobotModel so that the
// simulated kinematics and the analytic FK cannot drift apart. Built from
// primitives only (capsules, cylinders, boxes): the repository needs no meshes.
#pragma once

#include <string>
#include <string_view>

#include "robot/robot_model.h"

namespace lookat::robot::mjcf {

// Names in the generated model that other modules look up.
// Rail and arm joints are named joint_name(i) (robot_model.h).
inline constexpr std::string_view kGripperLeftJoint = "gripper_left";    ///< slide, = width / 2
inline constexpr std::string_view kGripperRightJoint = "gripper_right";  ///< coupled to the left
inline constexpr std::string_view kTcpSite = "tcp";             ///< TCP frame (RobotModel::R_flange_tcp)
inline constexpr std::string_view kCameraSite = "camera";       ///< camera frame (z optical axis)
inline constexpr std::string_view kEgoCamera = "ego";           ///< MuJoCo camera on the viewpoint arm
inline constexpr std::string_view kOverviewCamera = "overview"; ///< fixed camera over the table
inline constexpr std::string_view kTopCamera = "top";           ///< fixed camera straight above the table
inline constexpr std::string_view kWristCamera = "wrist";       ///< camera on the gripper's hand
inline constexpr double kTimestep = 0.002;                      ///< s per physics step

/// Extra XML spliced into the scene, e.g. a task's objects.
struct SceneExtras {
  std::string assets;     ///< inside <asset>
  std::string worldbody;  ///< inside <worldbody>
};

/// Body of link i of an arm (0: base on the carriage, i: turned by joint i), e.g. "view_link3".
std::string link_body_name(Arm arm, int link);
/// Body of DH frame i of an arm (1..6 as "<arm>_frame<i>", 7 is the flange, "<arm>_flange").
std::string frame_body_name(Arm arm, int frame);

/// \brief A complete MJCF document: table, rails, both arms, gripper, camera,
/// position actuators for the 16 rail and arm joints and the gripper.
std::string scene_xml(const RobotModel& model, const SceneExtras& extras = {});

}  // namespace lookat::robot::mjcf
