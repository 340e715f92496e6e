#include "ik/ik_solver.h"

#include <nlopt.h>

#include <chrono>
#include <random>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "geometry/rotation.h"

namespace lookat::ik {
namespace {

using robot::FramePose;
using robot::Kinematics;
using robot::kArmDofs;
using robot::kSolveDim;
using Twist = Eigen::Matrix<double, 6, 1>;  // d cost / d (linear, angular) of a frame

Config config_from(const SolveVector& x, double gripper) {
  Config c;
  c.head<kSolveDim>() = x;
  c[robot::kGripper] = gripper;
  return c;
}

Kinematics fk(const robot::RobotModel& model, const SolveVector& x) {
  return robot::forward_kinematics(model, config_from(x, 0.0));
}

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

struct LookAtGeometry {
  Vec3 r;     // proj_line(p_t, p_v, p_f) - p_t
  double s;   // clamped projection parameter along p_v -> p_f
};

LookAtGeometry lookat_geometry(const Settings& settings, const Vec3& p_tcp, const Vec3& p_cam, const Mat3& R_cam) {
  const Vec3 p_t = p_tcp + settings.lookat_offset;
  const Vec3 u = settings.delta * R_cam.col(2);  // p_f - p_v
  const Vec3 v = p_t - p_cam;
  const double s = std::clamp(v.dot(u) / u.squaredNorm(), 0.0, 1.0);
  return {s * u - v, s};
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

std::string_view status_name(Status status) {
  switch (status) {
    case Status::converged: return "converged";
    case Status::not_converged: return "not_converged";
    case Status::invalid_input: return "invalid_input";
  }
  return "unknown";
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

Errors ee_errors(const robot::RobotModel& model, const EeTarget& target, const Config& c) {
  const Kinematics k = robot::forward_kinematics(model, c);
  Errors e;
  e.pos_m = (k.tcp.p_world - target.p_m).norm();
  e.rot_m = geometry::rotation_angle(k.tcp.R_world, target.R_m);
  e.pos_v = (k.camera.p_world - target.p_v).norm();
  e.rot_v = geometry::rotation_angle(k.camera.R_world, target.R_v);
  return e;
}

Errors lookat_errors(const robot::RobotModel& model, const Settings& settings, const LookAtTarget& target,
                     const Config& c) {
  const Kinematics k = robot::forward_kinematics(model, c);
  Errors e;
  e.pos_m = (k.tcp.p_world - target.p_m).norm();
  e.rot_m = geometry::rotation_angle(k.tcp.R_world, target.R_m);
  e.pos_v = (k.camera.p_world - target.p_v).norm();
  e.lookat = lookat_geometry(settings, k.tcp.p_world, k.camera.p_world, k.camera.R_world).r.norm();
  e.upright = std::abs(k.camera.R_world(2, 1));
  return e;
}

namespace {

// Mode-specific pieces, chosen by overload so run() is written once.
double cost_of(const robot::RobotModel& m, const Settings& s, const EeTarget& t, const SolveVector& x,
               SolveVector* g) {
  return ee_cost(m, s, t, x, g);
}
double cost_of(const robot::RobotModel& m, const Settings& s, const LookAtTarget& t, const SolveVector& x,
               SolveVector* g) {
  return lookat_cost(m, s, t, x, g);
}
Errors errors_of(const robot::RobotModel& m, const Settings&, const EeTarget& t, const Config& c) {
  return ee_errors(m, t, c);
}
Errors errors_of(const robot::RobotModel& m, const Settings& s, const LookAtTarget& t, const Config& c) {
  return lookat_errors(m, s, t, c);
}
bool within_tolerance(const Settings& s, const EeTarget&, const Errors& e) {
  return e.pos_m <= s.tol_pos_m && e.pos_v <= s.tol_pos_m && e.rot_m <= s.tol_rot_rad && e.rot_v <= s.tol_rot_rad;
}
bool within_tolerance(const Settings& s, const LookAtTarget&, const Errors& e) {
  return e.pos_m <= s.tol_pos_m && e.pos_v <= s.tol_pos_m && e.rot_m <= s.tol_rot_rad &&
         e.lookat <= s.tol_lookat_m && e.upright <= s.tol_upright;
}
bool target_finite(const EeTarget& t) {
  return t.p_m.allFinite() && t.R_m.allFinite() && t.p_v.allFinite() && t.R_v.allFinite();
}
bool target_finite(const LookAtTarget& t) { return t.p_m.allFinite() && t.R_m.allFinite() && t.p_v.allFinite(); }

// What NLopt's callback needs. One stage optimises a block of x (an arm, or
// both); the other entries stay fixed. Keeps the best point seen so that a
// stage that ends on a round-off error still returns its best configuration.
struct CallbackState {
  const robot::RobotModel* model;
  const Settings* settings;  // this stage's weights
  double (*cost)(const CallbackState&, const SolveVector&, SolveVector*);
  const void* target;
  int offset;          // first entry of the block in x
  SolveVector x;       // the full point; the block is overwritten on each call
  int evaluations = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  SolveVector best_x;
};

template <typename Target>
double typed_cost(const CallbackState& s, const SolveVector& x, SolveVector* g) {
  return cost_of(*s.model, *s.settings, *static_cast<const Target*>(s.target), x, g);
}

double nlopt_objective(unsigned n, const double* x_raw, double* grad_raw, void* data) {
  auto& state = *static_cast<CallbackState*>(data);
  SolveVector& x = state.x;
  x.segment(state.offset, n) = Eigen::Map<const Eigen::VectorXd>(x_raw, n);
  ++state.evaluations;
  double cost;
  if (grad_raw == nullptr) {
    cost = state.cost(state, x, nullptr);
  } else if (state.settings->gradients == Gradients::analytic) {
    SolveVector g;
    cost = state.cost(state, x, &g);
    Eigen::Map<Eigen::VectorXd>(grad_raw, n) = g.segment(state.offset, n);
  } else {
    cost = state.cost(state, x, nullptr);
    const double h = 1e-7;
    SolveVector probe = x;
    for (unsigned i = 0; i < n; ++i) {
      const int j = state.offset + static_cast<int>(i);
      probe[j] = x[j] + h;
      const double plus = state.cost(state, probe, nullptr);
      probe[j] = x[j] - h;
      const double minus = state.cost(state, probe, nullptr);
      probe[j] = x[j];
      grad_raw[i] = (plus - minus) / (2 * h);
    }
  }
  if (std::isfinite(cost) && cost < state.best_cost) {
    state.best_cost = cost;
    state.best_x = x;
  }
  return cost;
}

// Weights of one stage: only the terms that the stage's block moves.
Settings manip_stage(Settings s) {
  s.weights.p_v = s.weights.R_v = s.weights.lookat = s.weights.upright = 0.0;
  return s;
}
Settings view_stage(Settings s) {
  s.weights.p_m = s.weights.R_m = 0.0;
  return s;
}

// Residuals rho of one arm's stage (its cost is ||rho||^2 to first order) and
// their Jacobian over that arm's 8 joints; for the predictor step below.
using StageResiduals = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 7, 1>;
using StageJacobian = Eigen::Matrix<double, Eigen::Dynamic, kArmDofs, 0, 7, kArmDofs>;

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

// One damped least-squares (Gauss-Newton) step for an arm from the warm start,
// kept only if it lowers that stage's cost: it puts SLSQP, whose quasi-Newton
// model starts from the identity, next to the solution, and being the
// minimum-norm step it does not move the arm along its redundancy.
template <typename Target>
void predict(const robot::RobotModel& model, const Settings& stage, const Target& target, robot::Arm arm,
             SolveVector& x) {
  const Kinematics k = fk(model, x);
  StageResiduals rho;
  StageJacobian J;
  stage_residuals(stage, target, k, arm, rho, J);
  constexpr double kDamping = 1e-4;
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 7, 7> JJt =
      J * J.transpose() + kDamping * decltype(J * J.transpose())::Identity(J.rows(), J.rows());
  Eigen::Matrix<double, kArmDofs, 1> step = -J.transpose() * JJt.ldlt().solve(rho);
  // A trust region: far from the solution the linear model is poor and a long
  // step could land the arm in another branch of its redundancy.
  constexpr double kMaxStep = 0.1;
  const double longest = step.cwiseAbs().maxCoeff();
  if (longest > kMaxStep) step *= kMaxStep / longest;
  const int offset = robot::arm_offset(arm);
  SolveVector candidate = x;
  candidate.segment<kArmDofs>(offset) += step;
  candidate = candidate.cwiseMax(model.lower.head<kSolveDim>()).cwiseMin(model.upper.head<kSolveDim>());
  if (candidate.allFinite() && cost_of(model, stage, target, candidate, nullptr) < cost_of(model, stage, target, x, nullptr)) {
    x = candidate;
  }
}

}  // namespace

// One SLSQP optimiser per block: manipulation arm c[0..7], viewpoint arm
// c[8..15], and both.
struct Solver::Nlopt {
  struct Block {
    nlopt_opt opt = nullptr;
    int offset = 0;
  };
  Block manip, view, both;
  ~Nlopt() {
    for (Block* b : {&manip, &view, &both}) {
      if (b->opt) nlopt_destroy(b->opt);
    }
  }
};

Solver::Solver(const robot::RobotModel& model, Settings settings)
    : model_(model), settings_(settings), nlopt_(std::make_unique<Nlopt>()) {
  const auto make = [&](Nlopt::Block& block, int offset, int size) {
    block.offset = offset;
    block.opt = nlopt_create(NLOPT_LD_SLSQP, size);
    if (!block.opt) throw std::runtime_error("NLopt could not create an LD_SLSQP optimiser");
    nlopt_set_lower_bounds(block.opt, model.lower.data() + offset);
    nlopt_set_upper_bounds(block.opt, model.upper.data() + offset);
    nlopt_set_stopval(block.opt, settings.stop_cost);
    nlopt_set_xtol_rel(block.opt, settings.xtol_rel);
    nlopt_set_maxeval(block.opt, settings.max_evaluations);
  };
  make(nlopt_->manip, robot::kManipRail, kArmDofs);
  make(nlopt_->view, robot::kViewRail, kArmDofs);
  make(nlopt_->both, 0, kSolveDim);
}

Solver::~Solver() = default;

Result Solver::solve(const EeTarget& target, const Config& q_start) { return run(target, q_start); }
Result Solver::solve(const LookAtTarget& target, const Config& q_start) { return run(target, q_start); }

Result Solver::solve_gripper_arm(const Vec3& p_m, const Mat3& R_m, const Config& q_start) {
  // As EE IK with the camera's target where the camera is: its terms are
  // zero, and the viewpoint stage is not run, so its joints stay as they are.
  const robot::Kinematics k = robot::forward_kinematics(model_, robot::finite_within_limits(model_, q_start));
  return run(EeTarget{p_m, R_m, k.camera.p_world, k.camera.R_world}, q_start, /*gripper_arm_only=*/true);
}

template <typename Target>
Result Solver::run(const Target& target, const Config& q_start, bool gripper_arm_only) {
  const auto t0 = std::chrono::steady_clock::now();
  Result best = solve_once(target, q_start, gripper_arm_only);
  if (best.status == Status::not_converged && !gripper_arm_only) {
    const Config warm = robot::finite_within_limits(model_, q_start);
    int evaluations = best.iterations;
    for (int k = 1; k <= settings_.restarts; ++k) {
      std::mt19937_64 rng(0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(k));
      Config start = warm;
      for (int i = 0; i < kSolveDim; ++i) {
        const bool viewpoint = i >= robot::arm_offset(robot::Arm::viewpoint);
        if (viewpoint || k % 2 == 0) {
          start[i] = std::uniform_real_distribution<double>(model_.lower[i], model_.upper[i])(rng);
        }
      }
      Result r = solve_once(target, start, false);
      evaluations += r.iterations;
      const bool better = r.status == Status::converged || r.cost < best.cost;
      if (better) {
        best = r;
        best.restarts = k;
      }
      if (best.status == Status::converged) break;
    }
    best.iterations = evaluations;
  }
  best.time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return best;
}

template <typename Target>
Result Solver::solve_once(const Target& target, const Config& q_start, bool gripper_arm_only) {
  const auto t0 = std::chrono::steady_clock::now();
  Result result;
  // A start with NaN or infinite entries falls back to the home pose there.
  const Config start = robot::finite_within_limits(model_, q_start);
  result.q = start;
  if (!q_start.allFinite() || !target_finite(target)) {
    result.status = Status::invalid_input;
    result.errors = errors_of(model_, settings_, target, start);
    result.cost = std::numeric_limits<double>::quiet_NaN();
    if (target_finite(target)) result.cost = cost_of(model_, settings_, target, start.head<kSolveDim>(), nullptr);
    result.time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }

  SolveVector x = start.head<kSolveDim>();
  const auto optimise = [&](Nlopt::Block& block, const Settings& stage) {
    CallbackState state{&model_, &stage, &typed_cost<Target>, &target, block.offset, x, 0,
                        cost_of(model_, stage, target, x, nullptr), x};
    nlopt_set_min_objective(block.opt, nlopt_objective, &state);
    const unsigned n = nlopt_get_dimension(block.opt);
    Eigen::VectorXd block_x = x.segment(block.offset, n);
    double final_cost = 0;
    nlopt_optimize(block.opt, block_x.data(), &final_cost);  // any outcome: keep the best point seen
    x = state.best_x;
    result.iterations += state.evaluations;
  };
  const auto errors_now = [&] { return errors_of(model_, settings_, target, config_from(x, start[robot::kGripper])); };

  // Every term of either objective is zero at a reachable target, so the arms
  // are solved one after the other (EE IK separates exactly; for Look-At IK
  // the camera stage aims at the TCP the gripper stage reached). Where that
  // does not meet the tolerances, both arms are optimised together on the
  // whole objective, which then trades the terms against each other.
  const Settings manip = manip_stage(settings_);
  const Settings view = view_stage(settings_);
  predict(model_, manip, target, robot::Arm::manipulation, x);
  optimise(nlopt_->manip, manip);
  if (gripper_arm_only) {
    result.q = robot::clamp_to_limits(model_, config_from(x, start[robot::kGripper]));
    result.q.segment<robot::kArmDofs>(robot::arm_offset(robot::Arm::viewpoint)) =
        start.segment<robot::kArmDofs>(robot::arm_offset(robot::Arm::viewpoint));
    result.cost = cost_of(model_, settings_, target, result.q.head<kSolveDim>(), nullptr);
    result.errors = errors_of(model_, settings_, target, result.q);
    result.status = within_tolerance(settings_, target, result.errors) ? Status::converged : Status::not_converged;
    result.time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }
  predict(model_, view, target, robot::Arm::viewpoint, x);
  optimise(nlopt_->view, view);
  if (std::is_same_v<Target, LookAtTarget> && !within_tolerance(settings_, target, errors_now())) {
    optimise(nlopt_->both, settings_);
  }

  result.q = robot::clamp_to_limits(model_, config_from(x, start[robot::kGripper]));
  result.cost = cost_of(model_, settings_, target, result.q.head<kSolveDim>(), nullptr);
  result.errors = errors_of(model_, settings_, target, result.q);
  result.status = within_tolerance(settings_, target, result.errors) ? Status::converged : Status::not_converged;
  result.time_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace lookat::ik
