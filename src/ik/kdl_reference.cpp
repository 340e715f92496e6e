#include "ik/kdl_reference.h"

#include <chrono>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>

#include "geometry/rotation.h"

namespace lookat::ik {
namespace {

KDL::Rotation kdl_rotation(const Mat3& R) {
  return KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
}
KDL::Vector kdl_vector(const Vec3& p) { return KDL::Vector(p.x(), p.y(), p.z()); }

// The chain of robot/kinematics.cpp: the rail slides along world y, the arm
// base is turned by the mount's yaw, then the seven DH rows (standard DH:
// Rz(q) Tz(d) Tx(a) Rx(alpha)), then the TCP's fixed transform.
KDL::Chain gripper_arm_chain(const robot::RobotModel& model) {
  const robot::ArmMount& mount = model.mounts[static_cast<int>(robot::Arm::manipulation)];
  KDL::Chain chain;
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::TransY),
                                KDL::Frame(KDL::Rotation::RotZ(mount.yaw), kdl_vector(mount.p_world_base0))));
  for (const robot::DhRow& row : model.dh) {
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(row.a, row.alpha, row.d, 0.0)));
  }
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None),
                                KDL::Frame(kdl_rotation(model.R_flange_tcp), kdl_vector(model.p_flange_tcp))));
  return chain;
}

}  // namespace

struct KdlGripperArmSolver::Impl {
  const robot::RobotModel& model;
  double time_limit_us;
  KDL::Chain chain;
  KDL::JntArray lower, upper;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainIkSolverVel_pinv velocity_ik;
  KDL::ChainIkSolverPos_NR_JL position_ik;

  Impl(const robot::RobotModel& m, double eps, double limit_us)
      : model(m),
        time_limit_us(limit_us),
        chain(gripper_arm_chain(m)),
        lower(limits(m.lower)),
        upper(limits(m.upper)),
        fk(chain),
        velocity_ik(chain),
        position_ik(chain, lower, upper, fk, velocity_ik, /*maxiter=*/1, eps) {}

  static KDL::JntArray limits(const Config& c) {
    KDL::JntArray out(robot::kArmDofs);
    out.data = c.segment<robot::kArmDofs>(robot::kManipRail);
    return out;
  }
};

KdlGripperArmSolver::KdlGripperArmSolver(const robot::RobotModel& model, double eps, double time_limit_us)
    : impl_(std::make_unique<Impl>(model, eps, time_limit_us)) {}

KdlGripperArmSolver::~KdlGripperArmSolver() = default;

Result KdlGripperArmSolver::solve(const Vec3& p_m, const Mat3& R_m, const Config& q_start) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed_us = [&] {
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  };
  Result result;
  result.q = robot::finite_within_limits(impl_->model, q_start);
  KDL::JntArray q(robot::kArmDofs), q_out(robot::kArmDofs);
  q.data = result.q.segment<robot::kArmDofs>(robot::kManipRail);
  const KDL::Frame target(kdl_rotation(R_m), kdl_vector(p_m));
  result.status = Status::not_converged;
  do {
    const int rc = impl_->position_ik.CartToJnt(q, target, q_out);
    ++result.iterations;
    q = q_out;
    if (rc >= 0) {
      result.status = Status::converged;
      break;
    }
  } while (elapsed_us() < impl_->time_limit_us);
  result.q.segment<robot::kArmDofs>(robot::kManipRail) = q.data;
  const robot::FramePose tcp = tcp_pose(result.q);
  result.errors.pos_m = (tcp.p_world - p_m).norm();
  result.errors.rot_m = geometry::rotation_angle(tcp.R_world, R_m);
  result.time_us = elapsed_us();
  return result;
}

robot::FramePose KdlGripperArmSolver::tcp_pose(const Config& c) const {
  KDL::JntArray q(robot::kArmDofs);
  q.data = c.segment<robot::kArmDofs>(robot::kManipRail);
  KDL::Frame f;
  impl_->fk.JntToCart(q, f);
  robot::FramePose out;
  out.p_world = Vec3(f.p.x(), f.p.y(), f.p.z());
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.R_world(i, j) = f.M(i, j);
  }
  out.jacobian.setZero();
  return out;
}

}  // namespace lookat::ik
