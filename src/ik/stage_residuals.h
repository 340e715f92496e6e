// Internal to the ik module: what objective.cpp shares with the solver.
#pragma once

#include "ik/ik_solver.h"

namespace lookat::ik {

Config config_from(const SolveVector& x, double gripper);
robot::Kinematics fk(const robot::RobotModel& model, const SolveVector& x);

struct LookAtGeometry {
  Vec3 r;    ///< proj_line(p_t, p_v, p_f) - p_t
  double s;  ///< clamped projection parameter along p_v -> p_f
};
LookAtGeometry lookat_geometry(const Settings& settings, const Vec3& p_tcp, const Vec3& p_cam, const Mat3& R_cam);

/// The residuals of a target at FK results `k` (ee_errors and lookat_errors without the FK).
Errors errors_from(const Settings& settings, const EeTarget& target, const robot::Kinematics& k);
Errors errors_from(const Settings& settings, const LookAtTarget& target, const robot::Kinematics& k);

/// Residuals rho of one arm's stage (the stage's cost is ||rho||^2 exactly)
/// and their Jacobian over that arm's 8 joints: the gripper arm's pose terms,
/// or the viewpoint arm's terms with the TCP where `k` has it.
using StageResiduals = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 7, 1>;
using StageJacobian = Eigen::Matrix<double, Eigen::Dynamic, robot::kArmDofs, 0, 7, robot::kArmDofs>;
void stage_residuals(const Settings& s, const EeTarget& t, const robot::Kinematics& k, robot::Arm arm,
                     StageResiduals& rho, StageJacobian& J);
void stage_residuals(const Settings& s, const LookAtTarget& t, const robot::Kinematics& k, robot::Arm arm,
                     StageResiduals& rho, StageJacobian& J);

}  // namespace lookat::ik
