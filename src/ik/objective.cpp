// The objectives of ik_solver.h, their gradients, residuals and the stage
// residuals the solver's Levenberg-Marquardt steps use.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry/rotation.h"
#include "ik/ik_solver.h"
#include "ik/stage_residuals.h"

namespace lookat::ik {

using robot::FramePose;
using robot::Kinematics;
using robot::kArmDofs;
using robot::kSolveDim;

Config config_from(const SolveVector& x, double gripper) {
  Config c;
  c.head<kSolveDim>() = x;
  c[robot::kGripper] = gripper;
  return c;
}

Kinematics fk(const robot::RobotModel& model, const SolveVector& x) {
  return robot::forward_kinematics(model, config_from(x, 0.0));
}

namespace {

using Twist = Eigen::Matrix<double, 6, 1>;  // d cost / d (linear, angular) of a frame

// Position term w ||p - p*||^2 and its gradient with respect to the frame twist.
double position_term(double w, const Vec3& p, const Vec3& p_target, Twist& g) {
  const Vec3 e = p - p_target;
  g.head<3>() += 2.0 * w * e;
  return w * e.squaredNorm();
}

// Rotation term w d(R, R*) = w (theta / 2)^2. With phi = log(R* R^T) (world
// frame), a world-frame rotation delta of R changes theta^2 by -2 phi . delta,
// so the gradient with respect to the angular velocity is -w phi / 2.
double rotation_term(double w, const Mat3& R, const Mat3& R_target, Twist& g) {
  const Vec3 phi = geometry::log_so3(R_target * R.transpose());
  g.tail<3>() += -0.5 * w * phi;
  return 0.25 * w * phi.squaredNorm();
}

// The terms both objectives share: gripper position and rotation, camera position.
double shared_terms(const Weights& w, const Kinematics& k, const Vec3& p_m, const Mat3& R_m, const Vec3& p_v,
                    Twist& g_m, Twist& g_v) {
  return position_term(w.p_m, k.tcp.p_world, p_m, g_m) + rotation_term(w.R_m, k.tcp.R_world, R_m, g_m) +
         position_term(w.p_v, k.camera.p_world, p_v, g_v);
}

// Chain rule through each arm's Jacobian: d cost / d c[0..15].
void write_gradient(const Kinematics& k, const Twist& g_m, const Twist& g_v, SolveVector* gradient) {
  if (!gradient) return;
  gradient->segment<kArmDofs>(robot::kManipRail) = k.tcp.jacobian.transpose() * g_m;
  gradient->segment<kArmDofs>(robot::kViewRail) = k.camera.jacobian.transpose() * g_v;
}

}  // namespace

LookAtGeometry lookat_geometry(const Settings& settings, const Vec3& p_tcp, const Vec3& p_cam, const Mat3& R_cam) {
  const Vec3 p_t = p_tcp + settings.lookat_offset;
  const Vec3 u = settings.delta * R_cam.col(2);  // p_f - p_v
  const Vec3 v = p_t - p_cam;
  const double s = std::clamp(v.dot(u) / u.squaredNorm(), 0.0, 1.0);
  return {s * u - v, s};
}

std::string_view status_name(Status status) {
  switch (status) {
    case Status::converged: return "converged";
    case Status::not_converged: return "not_converged";
    case Status::invalid_input: return "invalid_input";
    case Status::tcp_unreachable: return "tcp_unreachable";
    case Status::camera_unreachable: return "camera_unreachable";
    case Status::camera_at_target: return "camera_at_target";
  }
  return "unknown";
}

std::string_view formulation_name(Formulation formulation) {
  return formulation == Formulation::weighted ? "weighted" : "tcp_constrained";
}

Formulation formulation_from_name(std::string_view name) {
  if (name == "weighted") return Formulation::weighted;
  if (name == "tcp_constrained") return Formulation::tcp_constrained;
  throw std::invalid_argument("unknown IK formulation '" + std::string(name) + "': choose weighted or tcp_constrained");
}

double ee_cost(const robot::RobotModel& model, const Settings& settings, const EeTarget& target,
               const SolveVector& x, SolveVector* gradient) {
  const Kinematics k = fk(model, x);
  const Weights& w = settings.weights;
  Twist g_m = Twist::Zero(), g_v = Twist::Zero();
  const double cost = shared_terms(w, k, target.p_m, target.R_m, target.p_v, g_m, g_v) +
                      rotation_term(w.R_v, k.camera.R_world, target.R_v, g_v);
  write_gradient(k, g_m, g_v, gradient);
  return cost;
}

double lookat_cost(const robot::RobotModel& model, const Settings& settings, const LookAtTarget& target,
                   const SolveVector& x, SolveVector* gradient) {
  const Kinematics k = fk(model, x);
  const Weights& w = settings.weights;
  Twist g_m = Twist::Zero(), g_v = Twist::Zero();
  double cost = shared_terms(w, k, target.p_m, target.R_m, target.p_v, g_m, g_v);

  // J_vo = ||r||^2 with r = s u - v, u = delta w_z, v = p_t - p_v. Where s is
  // not clamped, r is orthogonal to u and ds drops out, so in every case
  // dr = s du - dv with du = delta (omega x w_z), dv = dp_t - dp_v.
  const Mat3& R_cam = k.camera.R_world;
  const LookAtGeometry look = lookat_geometry(settings, k.tcp.p_world, k.camera.p_world, R_cam);
  cost += w.lookat * look.r.squaredNorm();
  g_m.head<3>() += -2.0 * w.lookat * look.r;
  g_v.head<3>() += 2.0 * w.lookat * look.r;
  g_v.tail<3>() += 2.0 * w.lookat * look.s * settings.delta * R_cam.col(2).cross(look.r);

  // J_vs = (w_y . z)^2; d w_y = omega x w_y.
  const Vec3 w_y = R_cam.col(1);
  cost += w.upright * w_y.z() * w_y.z();
  g_v.tail<3>() += 2.0 * w.upright * w_y.z() * w_y.cross(Vec3::UnitZ());

  write_gradient(k, g_m, g_v, gradient);
  return cost;
}

Errors errors_from(const Settings&, const EeTarget& target, const Kinematics& k) {
  Errors e;
  e.pos_m = (k.tcp.p_world - target.p_m).norm();
  e.rot_m = geometry::rotation_angle(k.tcp.R_world, target.R_m);
  e.pos_v = (k.camera.p_world - target.p_v).norm();
  e.rot_v = geometry::rotation_angle(k.camera.R_world, target.R_v);
  return e;
}

Errors errors_from(const Settings& settings, const LookAtTarget& target, const Kinematics& k) {
  Errors e;
  e.pos_m = (k.tcp.p_world - target.p_m).norm();
  e.rot_m = geometry::rotation_angle(k.tcp.R_world, target.R_m);
  e.pos_v = (k.camera.p_world - target.p_v).norm();
  e.lookat = lookat_geometry(settings, k.tcp.p_world, k.camera.p_world, k.camera.R_world).r.norm();
  e.upright = std::abs(k.camera.R_world(2, 1));
  const Vec3 w_z = k.camera.R_world.col(2);
  const Vec3 to_target = k.tcp.p_world + settings.lookat_offset - k.camera.p_world;
  e.view_angle = std::atan2(w_z.cross(to_target).norm(), w_z.dot(to_target));
  return e;
}

Errors ee_errors(const robot::RobotModel& model, const EeTarget& target, const Config& c) {
  return errors_from(Settings{}, target, robot::forward_kinematics(model, c));
}

Errors lookat_errors(const robot::RobotModel& model, const Settings& settings, const LookAtTarget& target,
                     const Config& c) {
  return errors_from(settings, target, robot::forward_kinematics(model, c));
}

namespace {

void pose_residuals(double w_p, double w_R, const FramePose& f, const Vec3& p_target, const Mat3& R_target,
                    StageResiduals& rho, StageJacobian& J) {
  rho.resize(6);
  J.resize(6, kArmDofs);
  rho.head<3>() = std::sqrt(w_p) * (f.p_world - p_target);
  J.topRows<3>() = std::sqrt(w_p) * f.jacobian.topRows<3>();
  // w (theta/2)^2 = ||sqrt(w) phi / 2||^2 with phi = log(R* R^T); d phi = -omega to first order.
  rho.tail<3>() = std::sqrt(w_R) * 0.5 * geometry::log_so3(R_target * f.R_world.transpose());
  J.bottomRows<3>() = -std::sqrt(w_R) * 0.5 * f.jacobian.bottomRows<3>();
}

}  // namespace

void stage_residuals(const Settings& s, const EeTarget& t, const Kinematics& k, robot::Arm arm, StageResiduals& rho,
                     StageJacobian& J) {
  if (arm == robot::Arm::manipulation) {
    pose_residuals(s.weights.p_m, s.weights.R_m, k.tcp, t.p_m, t.R_m, rho, J);
  } else {
    pose_residuals(s.weights.p_v, s.weights.R_v, k.camera, t.p_v, t.R_v, rho, J);
  }
}

void stage_residuals(const Settings& s, const LookAtTarget& t, const Kinematics& k, robot::Arm arm,
                     StageResiduals& rho, StageJacobian& J) {
  if (arm == robot::Arm::manipulation) {
    pose_residuals(s.weights.p_m, s.weights.R_m, k.tcp, t.p_m, t.R_m, rho, J);
    return;
  }
  const Mat3& R = k.camera.R_world;
  const auto J_p = k.camera.jacobian.topRows<3>();
  const auto J_w = k.camera.jacobian.bottomRows<3>();
  const LookAtGeometry look = lookat_geometry(s, k.tcp.p_world, k.camera.p_world, R);
  rho.resize(7);
  J.resize(7, kArmDofs);
  rho.head<3>() = std::sqrt(s.weights.p_v) * (k.camera.p_world - t.p_v);
  J.topRows<3>() = std::sqrt(s.weights.p_v) * J_p;
  // dr = s delta (omega x w_z) + dp_v with the gripper fixed.
  rho.segment<3>(3) = std::sqrt(s.weights.lookat) * look.r;
  J.middleRows<3>(3) = std::sqrt(s.weights.lookat) * (J_p - look.s * s.delta * geometry::skew(R.col(2)) * J_w);
  rho[6] = std::sqrt(s.weights.upright) * R(2, 1);
  J.row(6) = std::sqrt(s.weights.upright) * (R.col(1).cross(Vec3::UnitZ())).transpose() * J_w;
}

}  // namespace lookat::ik
