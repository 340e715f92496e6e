// KDL's joint-limited Newton-Raphson IK (ChainIkSolverPos_NR_JL, Orocos KDL)
// on the gripper arm's chain (its rail and J1..J7 to the TCP), built from the
// same robot model: the reference that TRAC-IK improves on, for `lookat bench
// ik`. Run as TRAC-IK's own benchmark runs it: one Newton step per call,
// called until it converges or the time limit passes.
#pragma once

#include <memory>

#include "ik/ik_solver.h"

namespace lookat::ik {

class KdlGripperArmSolver {
 public:
  /// eps: KDL's tolerance on each component of the pose error twist (m, rad).
  KdlGripperArmSolver(const robot::RobotModel& model, double eps, double time_limit_us);
  ~KdlGripperArmSolver();
  KdlGripperArmSolver(const KdlGripperArmSolver&) = delete;
  KdlGripperArmSolver& operator=(const KdlGripperArmSolver&) = delete;

  /// \brief The gripper arm to the TCP pose (p_m, R_m) from q_start's joints;
  /// the viewpoint arm and gripper keep q_start's. converged when KDL says so.
  Result solve(const Vec3& p_m, const Mat3& R_m, const Config& q_start);

  /// \brief The TCP's pose at c by KDL's forward kinematics (to test the chain).
  robot::FramePose tcp_pose(const Config& c) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lookat::ik
