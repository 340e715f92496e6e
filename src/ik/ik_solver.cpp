#include "ik/ik_solver.h"

#include <nlopt.h>

#include <chrono>
#include <random>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "geometry/rotation.h"
#include "ik/stage_residuals.h"

namespace lookat::ik {
namespace {

using robot::Kinematics;
using robot::kArmDofs;
using robot::kSolveDim;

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
// Whether one arm's part of the target is within its tolerances.
bool arm_within_tolerance(const Settings& s, const EeTarget&, robot::Arm arm, const Errors& e) {
  if (arm == robot::Arm::manipulation) return e.pos_m <= s.tol_pos_m && e.rot_m <= s.tol_rot_rad;
  return e.pos_v <= s.tol_camera_pos_m && e.rot_v <= s.tol_rot_rad;
}
bool arm_within_tolerance(const Settings& s, const LookAtTarget&, robot::Arm arm, const Errors& e) {
  if (arm == robot::Arm::manipulation) return e.pos_m <= s.tol_pos_m && e.rot_m <= s.tol_rot_rad;
  return e.pos_v <= s.tol_camera_pos_m && e.lookat <= s.tol_lookat_m && e.upright <= s.tol_upright &&
         e.view_angle <= s.tol_view_rad;
}
template <typename Target>
bool within_tolerance(const Settings& s, const Target& t, const Errors& e) {
  return arm_within_tolerance(s, t, robot::Arm::manipulation, e) && arm_within_tolerance(s, t, robot::Arm::viewpoint, e);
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

// SLSQP over one block of x (an arm, or both) on a stage's objective, from x;
// any outcome keeps the best point seen.
template <typename Target>
void slsqp(nlopt_opt opt, int offset, const robot::RobotModel& model, const Settings& stage, const Target& target,
           SolveVector& x, int& evaluations) {
  CallbackState state{&model, &stage, &typed_cost<Target>, &target, offset, x, 0,
                      cost_of(model, stage, target, x, nullptr), x};
  nlopt_set_min_objective(opt, nlopt_objective, &state);
  const unsigned n = nlopt_get_dimension(opt);
  Eigen::VectorXd block_x = x.segment(offset, n);
  double final_cost = 0;
  nlopt_optimize(opt, block_x.data(), &final_cost);
  x = state.best_x;
  evaluations += state.evaluations;
}

// Levenberg-Marquardt on one arm's stage residuals, each step projected onto
// the joint limits, from x with its FK in k (both updated). From a warm start
// next to the solution it meets the tolerances in two or three FKs of one arm,
// where SLSQP, whose quasi-Newton model starts from the identity, needs a
// dozen of both. Runs until the cost is below stop_cost or progress stalls;
// returns whether the arm's part of the target is then met.
template <typename Target>
bool levenberg_marquardt(const robot::RobotModel& model, const Settings& stage, const Target& target, robot::Arm arm,
                         SolveVector& x, Kinematics& k, int& evaluations) {
  constexpr int kMaxSteps = 30;
  constexpr double kMaxStep = 0.2;  // rad (m on the rail): a trust region, as in predict()
  const int offset = robot::arm_offset(arm);
  robot::FramePose& frame = arm == robot::Arm::manipulation ? k.tcp : k.camera;
  StageResiduals rho;
  StageJacobian J;
  stage_residuals(stage, target, k, arm, rho, J);
  double cost = rho.squaredNorm();
  double damping = 1e-6;
  for (int step_index = 0; step_index < kMaxSteps; ++step_index) {
    // Within the tolerances and as far as SLSQP would go (stop_cost): one
    // more step costs one FK where the convergence is quadratic.
    if (cost <= stage.stop_cost && arm_within_tolerance(stage, target, arm, errors_from(stage, target, k))) return true;
    // A joint on a limit that the step would push past is held (its column
    // dropped), else clipping the step there would slow the others to a crawl.
    const auto q_now = x.segment<kArmDofs>(offset);
    Eigen::Matrix<double, kArmDofs, 1> free = Eigen::Matrix<double, kArmDofs, 1>::Ones();
    Eigen::Matrix<double, kArmDofs, 1> step;
    for (int pass = 0; pass < 3; ++pass) {
      const StageJacobian J_free = J * free.asDiagonal();
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 7, 7> JJt =
          J_free * J_free.transpose() + damping * decltype(J * J.transpose())::Identity(J.rows(), J.rows());
      step = -J_free.transpose() * JJt.ldlt().solve(rho);
      bool held_more = false;
      for (int i = 0; i < kArmDofs; ++i) {
        const bool pushes_out = (step[i] < 0 && q_now[i] <= model.lower[offset + i]) ||
                                (step[i] > 0 && q_now[i] >= model.upper[offset + i]);
        if (free[i] != 0 && pushes_out) {
          free[i] = 0;
          held_more = true;
        }
      }
      if (!held_more) break;
    }
    const double longest = step.cwiseAbs().maxCoeff();
    if (longest > kMaxStep) step *= kMaxStep / longest;
    Eigen::Matrix<double, kArmDofs, 1> q_arm = (q_now + step)
                                                   .cwiseMax(model.lower.segment<kArmDofs>(offset))
                                                   .cwiseMin(model.upper.segment<kArmDofs>(offset));
    const robot::FramePose kept = frame;
    robot::frame_kinematics(model, arm, q_arm, frame);
    ++evaluations;
    StageResiduals rho_new;
    StageJacobian J_new;
    stage_residuals(stage, target, k, arm, rho_new, J_new);
    const double cost_new = rho_new.squaredNorm();
    if (q_arm.allFinite() && std::isfinite(cost_new) && cost_new < cost) {
      x.segment<kArmDofs>(offset) = q_arm;
      rho = rho_new;
      J = J_new;
      cost = cost_new;
      damping = std::max(damping * 0.1, 1e-12);
    } else {
      frame = kept;
      damping *= 100.0;
      if (damping > 1e2) break;
    }
  }
  // Stalled: at a minimum whose cost is not zero (a camera target slightly out
  // of reach), where SLSQP would stop too, or on a joint limit. Within the
  // tolerances that is an answer; else SLSQP takes over.
  return arm_within_tolerance(stage, target, arm, errors_from(stage, target, k));
}

double elapsed_us(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

// The answer to a start or target with NaN or infinite entries: the start
// (made finite and within the limits), its residuals, and its cost where the
// target is finite.
template <typename Target>
Result invalid_input_result(const robot::RobotModel& model, const Settings& settings, const Target& target,
                            const Config& start, std::chrono::steady_clock::time_point t0) {
  Result result;
  result.q = start;
  result.status = Status::invalid_input;
  result.errors = errors_of(model, settings, target, start);
  result.cost = target_finite(target) ? cost_of(model, settings, target, start.head<kSolveDim>(), nullptr)
                                      : std::numeric_limits<double>::quiet_NaN();
  result.time_us = elapsed_us(t0);
  return result;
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
  if (settings_.formulation == Formulation::tcp_constrained) return solve_constrained(target, q_start, gripper_arm_only);
  const auto t0 = std::chrono::steady_clock::now();
  Result best = solve_once(target, q_start, gripper_arm_only);
  if (best.status == Status::not_converged && !gripper_arm_only) {
    const Config warm = robot::finite_within_limits(model_, q_start);
    int evaluations = best.iterations;
    for (int k = 1; k <= settings_.restarts; ++k) {
      if (settings_.time_limit_us > 0 && elapsed_us(t0) >= settings_.time_limit_us) break;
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
  best.time_us = elapsed_us(t0);
  return best;
}

template <typename Target>
Result Solver::solve_once(const Target& target, const Config& q_start, bool gripper_arm_only) {
  const auto t0 = std::chrono::steady_clock::now();
  // A start with NaN or infinite entries falls back to the home pose there.
  const Config start = robot::finite_within_limits(model_, q_start);
  if (!q_start.allFinite() || !target_finite(target)) return invalid_input_result(model_, settings_, target, start, t0);
  Result result;
  result.q = start;

  SolveVector x = start.head<kSolveDim>();
  const auto optimise = [&](Nlopt::Block& block, const Settings& stage) {
    slsqp(block.opt, block.offset, model_, stage, target, x, result.iterations);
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
    result.time_us = elapsed_us(t0);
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
  result.time_us = elapsed_us(t0);
  return result;
}

// The tcp_constrained formulation: the gripper arm to the TCP pose, then the
// viewpoint arm with the TCP held (see ik_solver.h).
template <typename Target>
Result Solver::solve_constrained(const Target& target, const Config& q_start, bool gripper_arm_only) {
  const auto t0 = std::chrono::steady_clock::now();
  const Config start = robot::finite_within_limits(model_, q_start);
  if (!q_start.allFinite() || !target_finite(target)) return invalid_input_result(model_, settings_, target, start, t0);
  Result result;
  result.q = start;
  SolveVector x = start.head<kSolveDim>();
  const bool tcp_met = solve_arm(target, robot::Arm::manipulation, manip_stage(settings_), t0, x, result);
  const bool camera_met =
      gripper_arm_only || solve_arm(target, robot::Arm::viewpoint, view_stage(settings_), t0, x, result);

  result.q = robot::clamp_to_limits(model_, config_from(x, start[robot::kGripper]));
  result.cost = cost_of(model_, settings_, target, result.q.head<kSolveDim>(), nullptr);
  result.errors = errors_of(model_, settings_, target, result.q);
  result.status = !tcp_met ? Status::tcp_unreachable : !camera_met ? Status::camera_unreachable : Status::converged;
  if constexpr (std::is_same_v<Target, LookAtTarget>) {
    // The camera asked to stand on the point it looks at: no view direction.
    const Vec3 p_t = target.p_m + settings_.lookat_offset;
    if (!gripper_arm_only && (target.p_v - p_t).norm() < settings_.tol_camera_pos_m) result.status = Status::camera_at_target;
  }
  result.time_us = elapsed_us(t0);
  return result;
}

// One arm of the tcp_constrained formulation: Levenberg-Marquardt from x, SLSQP from
// its end where it stalls, then restarts of this arm alone (its joints drawn
// within their limits from a generator seeded by the arm and the restart's
// index) until one meets the arm's tolerances; the lowest stage cost is kept.
template <typename Target>
bool Solver::solve_arm(const Target& target, robot::Arm arm, const Settings& stage,
                       std::chrono::steady_clock::time_point t0, SolveVector& x, Result& result) {
  const int offset = robot::arm_offset(arm);
  Nlopt::Block& block = arm == robot::Arm::manipulation ? nlopt_->manip : nlopt_->view;
  const auto attempt = [&](SolveVector& y) {
    Kinematics k = fk(model_, y);
    ++result.iterations;
    if (levenberg_marquardt(model_, stage, target, arm, y, k, result.iterations)) return true;
    slsqp(block.opt, block.offset, model_, stage, target, y, result.iterations);
    return arm_within_tolerance(stage, target, arm, errors_of(model_, stage, target, config_from(y, 0.0)));
  };
  SolveVector best = x;
  bool met = attempt(best);
  double best_cost = cost_of(model_, stage, target, best, nullptr);
  for (int k = 1; !met && k <= settings_.restarts; ++k) {
    if (settings_.time_limit_us > 0 && elapsed_us(t0) >= settings_.time_limit_us) break;
    std::mt19937_64 rng(0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(k) + static_cast<std::uint64_t>(arm));
    SolveVector y = x;
    for (int i = offset; i < offset + kArmDofs; ++i) {
      y[i] = std::uniform_real_distribution<double>(model_.lower[i], model_.upper[i])(rng);
    }
    met = attempt(y);
    const double cost = cost_of(model_, stage, target, y, nullptr);
    if (met || cost < best_cost) {
      best = y;
      best_cost = cost;
    }
    ++result.restarts;
  }
  x = best;
  return met;
}

}  // namespace lookat::ik
