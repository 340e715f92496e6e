// The 17-DOF dual-arm system: one description that the analytic kinematics
// (kinematics.h) and the generated MJCF (mjcf.h) both read.
//
// Configuration vector c (17 numbers):
//   [0]      manipulation arm rail (m, along world y)
//   [1..7]   manipulation arm joints J1..J7 (rad)
//   [8]      viewpoint arm rail (m, along world y)
//   [9..15]  viewpoint arm joints J1..J7 (rad)
//   [16]     gripper opening width (m)
//
// World frame: origin at the centre of the table top, z up. The rails run
// along y; the manipulation arm stands at x = -0.45 m facing +x, the
// viewpoint arm at x = +0.45 m facing -x.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string_view>

#include "geometry/rotation.h"

namespace lookat::robot {

using geometry::Mat3;
using geometry::Vec3;

inline constexpr int kConfigDim = 17;  ///< size of c
inline constexpr int kArmDofs = 8;     ///< rail + 7 revolute joints
inline constexpr int kSolveDim = 16;   ///< rail and arm joints of both arms
inline constexpr int kManipRail = 0;
inline constexpr int kViewRail = 8;
inline constexpr int kGripper = 16;

using Config = Eigen::Matrix<double, kConfigDim, 1>;

enum class Arm { manipulation = 0, viewpoint = 1 };

/// Index in c of the first (rail) joint of an arm.
constexpr int arm_offset(Arm arm) { return arm == Arm::manipulation ? kManipRail : kViewRail; }

/// One row of a standard Denavit-Hartenberg table:
/// T_{i-1,i} = Rz(theta_i) Tz(d) Tx(a) Rx(alpha).
struct DhRow {
  double a;
  double d;
  double alpha;
};

/// Where an arm's rail starts: rail position 0 puts the arm base (DH frame 0)
/// at p_world_base0, turned by yaw about world z; the rail moves it along world y.
struct ArmMount {
  Vec3 p_world_base0;
  double yaw;
};

/// The immutable model. All members are plain data so that a model can be
/// copied and edited (e.g. in tests); default_model() is the system of docs/guide.md's "Conventions".
struct RobotModel {
  std::array<DhRow, 7> dh;
  std::array<ArmMount, 2> mounts;  ///< indexed by Arm
  Config lower;                    ///< joint limits of c
  Config upper;
  Config home;                     ///< a ready pose: gripper down over the table, camera aside
  Vec3 p_flange_tcp;               ///< TCP in the manipulation flange frame
  Mat3 R_flange_tcp;               ///< TCP frame: see default_model()
  Vec3 p_flange_cam;               ///< camera in the viewpoint flange frame
  Mat3 R_cam_view;                 ///< viewpoint end-effector frame in the camera frame (see below)
  double camera_fovy_deg;          ///< vertical field of view
  double gripper_max_width;        ///< m
};

/// \brief The system of docs/guide.md's "Conventions": two xArm7 on +-0.37 m rails 0.9 m apart.
///
/// The TCP frame is the flange frame turned half a turn about flange x, so a
/// gripper pointing straight down with its fingers closing along world y has
/// the identity orientation (the paper's release applies the same half turn).
/// The camera frame is the viewpoint flange frame: z is the optical axis,
/// y the image right, x the image up. The state-action spaces describe the
/// viewpoint orientation by the viewpoint end-effector frame, the camera frame
/// turned by the same half turn about x (R_cam_view). The arms face each
/// other (the viewpoint arm's mount is turned by pi), so the spaces give each
/// arm's rotation in its own mount frame (spaces::R_world_mount): a camera
/// looking down at the table across from its arm then has a moderate
/// rotation, as a downward gripper does, away from the wraps of the
/// representations (Euler's +-pi, the quaternion's w = 0, axis-angle's pi).
const RobotModel& default_model();

/// \brief *model; throws std::invalid_argument naming `who` when it is null
/// (an options struct whose robot was not set).
const RobotModel& required(const RobotModel* model, std::string_view who);

/// Names of the 17 entries of c, e.g. "manip_rail", "view_j3", "gripper".
std::string_view joint_name(int index);

/// c clamped into [lower, upper].
Config clamp_to_limits(const RobotModel& model, const Config& c);
/// \brief c_now moved towards target by at most max_step (rad) per arm joint
/// and a quarter of it (m) per rail, as a real arm's speed limit allows in one
/// control step; the gripper entry is c_now's.
Config step_towards(const Config& c_now, const Config& target, double max_step);
/// c with any NaN or infinite entry replaced by the home pose's, then clamped.
Config finite_within_limits(const RobotModel& model, const Config& c);
/// True when every entry of c is finite and within the limits (with a tolerance).
bool within_limits(const RobotModel& model, const Config& c, double tolerance = 1e-9);

}  // namespace lookat::robot
