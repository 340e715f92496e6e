// The seven state-action spaces of the paper (§III-B). Data is recorded in
// C-space; every other space is derived by forward kinematics (encode) and
// goes back to C-space through its inverse (decode): identity, EE IK or
// Look-At IK. State and action of a space share one layout:
//
//   C     17  c
//   E_E   13  p_m, eul_m, p_v, eul_v, g
//   E_Q   15  p_m, q_m,   p_v, q_v,   g
//   E_AA  15  p_m, aa_m,  p_v, aa_v,  g
//   L_E   10  p_m, eul_m, p_v, g
//   L_Q   11  p_m, q_m,   p_v, g
//   L_AA  11  p_m, aa_m,  p_v, g
//
// p_m: TCP position, p_v: camera position (world frame, m); the rotations are
// those of the TCP frame and of the viewpoint end-effector frame (the camera
// frame turned half a turn about x, robot_model.h), each in its own arm's
// mount frame (the world turned by the mount's yaw: the arms face each other,
// and in the world frame the camera's rotation lies at the representations'
// wrap, a yaw near pi, in every demonstration; kRotationFrame); eul: extrinsic
// x-y-z Euler angles; q: quaternion (w, x, y, z), w >= 0; aa: unit axis and
// angle in [0, pi]; g: gripper width (m). See geometry/rotation.h.
//
// Two more, for fixed-camera baselines, leave the viewpoint arm out: it stays
// where it is (parked) and only the gripper arm moves.
//
//   M_C    9  c_m (manipulation rail, 7 joints, gripper)
//   M_E    7  p_m, eul_m, g                (gripper-arm-only IK)
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ik/ik_solver.h"

namespace lookat::spaces {

using robot::Config;

enum class Rotation { none, euler, quaternion, axis_angle };

/// \brief What frame the spaces' rotations are given in, as recorded in
/// run.json and policy.json ("rotation_frame"): arm_mount (each arm's mount
/// frame, the default) or world (the first cpu study's frame, in which the
/// camera's rotation wraps; a setting of training and of the study, so that
/// the wrap can be studied). Runs without the key gave them in the world
/// frame, which for the default robot changes the camera's rotation only (the
/// gripper arm's mount is not turned): see rotation_frame_matters.
enum class RotationFrame { world, arm_mount };
inline constexpr RotationFrame kDefaultRotationFrame = RotationFrame::arm_mount;
/// The frame runs recorded before the key existed gave their rotations in.
inline constexpr RotationFrame kUnrecordedRotationFrame = RotationFrame::world;
/// \brief "world" or "arm_mount".
constexpr std::string_view rotation_frame_name(RotationFrame frame) {
  return frame == RotationFrame::world ? "world" : "arm_mount";
}
inline constexpr std::string_view kDefaultRotationFrameName = rotation_frame_name(kDefaultRotationFrame);
/// \brief The frame of a name; std::invalid_argument naming both otherwise.
RotationFrame parse_rotation_frame(std::string_view name);
enum class Inverse { identity, ee_ik, lookat_ik };

struct Space {
  std::string_view name;  ///< what users type: C, E_E, E_Q, E_AA, L_E, L_Q, L_AA, M_C, M_E
  int dim;
  Rotation rotation;      ///< representation of the rotations (none for C and M_C)
  bool camera_rotation;   ///< E spaces carry the camera orientation; L spaces do not
  Inverse inverse;
  bool viewpoint_arm;     ///< the space moves the viewpoint arm (false: M_C, M_E)
  std::string_view description;
};

/// \brief The paper's seven spaces, in its order of increasing abstraction.
std::span<const Space> all();
/// \brief The manipulation-only spaces M_C and M_E (the viewpoint arm stays put).
std::span<const Space> manipulation_only();
/// \brief Any of the nine by name; throws std::invalid_argument naming the valid ones.
const Space& by_name(std::string_view name);
/// \brief "C, E_E, E_Q, E_AA, L_E, L_Q, L_AA, M_C, M_E".
std::string names_joined();

std::string_view inverse_name(Inverse inverse);
/// \brief Layout as text, e.g. "p_m(3) eul_m(3) p_v(3) g(1)".
std::string layout(const Space& space);
/// \brief One label per dimension, e.g. "p_m.x", "q_m.w", "g".
std::vector<std::string> labels(const Space& space);

/// \brief Whether the space's encoding differs between the world frame and
/// the arms' mount frames for this robot: it carries the rotation of an arm
/// whose mount is turned (E_E, E_Q, E_AA on the default robot).
bool rotation_frame_matters(const Space& space, const robot::RobotModel& model);

/// \brief The rotation an arm's entries of a space describe: its mount frame
/// in the world (the mount's yaw about world z).
robot::Mat3 R_world_mount(const robot::RobotModel& model, robot::Arm arm);
/// \brief The frame an arm's rotations are given in: R_world_mount for
/// arm_mount, the identity for world.
robot::Mat3 R_world_frame(const robot::RobotModel& model, robot::Arm arm, RotationFrame frame);

/// \brief The space's vector for configuration c, its rotations in frame.
Eigen::VectorXd encode(const Space& space, const robot::RobotModel& model, const Config& c,
                       RotationFrame frame = kDefaultRotationFrame);

struct Decoded {
  Config q;           ///< finite, within the joint limits
  ik::Result ik;      ///< for C: no iterations, status from the input
};

/// \brief The configuration for vector x, warm-started from c_now. Quaternions
/// and axes are normalised first (a network's output is not unit length).
Decoded decode(const Space& space, ik::Solver& solver, const Eigen::VectorXd& x, const Config& c_now,
               RotationFrame frame = kDefaultRotationFrame);

/// \brief As decode, but the viewpoint arm keeps c_now's joints: x's camera
/// part is ignored, its gripper part reached by the gripper arm alone (C: its
/// joints as given; the others: ik::Solver::solve_gripper_arm).
Decoded decode_gripper_arm(const Space& space, ik::Solver& solver, const Eigen::VectorXd& x, const Config& c_now,
                           RotationFrame frame = kDefaultRotationFrame);

/// \brief Bounds every reachable value lies within, per dimension: joint limits
/// for C; the arms' reach for positions; the ranges of the representations.
struct Bounds {
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
};
Bounds bounds(const Space& space, const robot::RobotModel& model);

}  // namespace lookat::spaces
