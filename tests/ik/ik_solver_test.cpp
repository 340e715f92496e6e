#include "ik/ik_solver.h"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <random>

#include "geometry/rotation.h"
#include "robot/kinematics.h"

#include "support/lookat_goals.h"

namespace lookat::ik {
namespace {

using robot::default_model;

// A configuration near home, so its poses make a reachable target.
Config perturbed_home(std::mt19937& rng, double amount) {
  std::uniform_real_distribution<double> u(-amount, amount);
  Config c = default_model().home;
  for (int i = 0; i < robot::kSolveDim; ++i) c[i] += u(rng) * ((i == 0 || i == 8) ? 0.3 : 1.0);
  return robot::clamp_to_limits(default_model(), c);
}

// Look-at configurations made offline (support/lookat_goals.h), checked below
// by forward kinematics: their targets are reachable by construction.
using testing::lookat_goals;

LookAtTarget lookat_target_of(const Config& c) {
  const robot::Kinematics k = robot::forward_kinematics(default_model(), c);
  return {k.tcp.p_world, k.tcp.R_world, k.camera.p_world};
}

EeTarget ee_target_of(const Config& c) {
  const robot::Kinematics k = robot::forward_kinematics(default_model(), c);
  return {k.tcp.p_world, k.tcp.R_world, k.camera.p_world, k.camera.R_world};
}

template <typename CostFn>
void expect_gradient_matches(CostFn cost, const SolveVector& x) {
  SolveVector analytic;
  cost(x, &analytic);
  const double h = 1e-6;
  for (int i = 0; i < robot::kSolveDim; ++i) {
    SolveVector plus = x, minus = x;
    plus[i] += h;
    minus[i] -= h;
    const double numeric = (cost(plus, nullptr) - cost(minus, nullptr)) / (2 * h);
    EXPECT_NEAR(analytic[i], numeric, 1e-6 * std::max(1.0, std::abs(numeric))) << "joint " << i;
  }
}

TEST(IkObjective, AnalyticGradientsMatchCentralDifferences) {
  std::mt19937 rng(11);
  Settings settings;
  settings.lookat_offset = Vec3(0.01, -0.02, 0.03);
  for (int trial = 0; trial < 20; ++trial) {
    const Config target_config = perturbed_home(rng, 0.8);
    const SolveVector x = perturbed_home(rng, 0.8).head<robot::kSolveDim>();
    const EeTarget ee = ee_target_of(target_config);
    LookAtTarget look = lookat_target_of(target_config);
    expect_gradient_matches(
        [&](const SolveVector& v, SolveVector* g) { return ee_cost(default_model(), settings, ee, v, g); }, x);
    expect_gradient_matches(
        [&](const SolveVector& v, SolveVector* g) { return lookat_cost(default_model(), settings, look, v, g); }, x);
  }
}

TEST(IkObjective, LookAtGradientWhenTheTargetIsBehindTheCamera) {
  // The clamped projection then sits at p_v: J_vo = ||p_t - p_v||^2.
  Settings settings;
  const Config c = default_model().home;
  const robot::Kinematics k = robot::forward_kinematics(default_model(), c);
  settings.lookat_offset = -2.0 * k.camera.R_world.col(2);  // far behind the camera
  const LookAtTarget look = lookat_target_of(c);
  const Vec3 p_t = k.tcp.p_world + settings.lookat_offset;
  ASSERT_LT((p_t - k.camera.p_world).dot(k.camera.R_world.col(2)), 0.0);
  const double cost = lookat_cost(default_model(), settings, look, c.head<robot::kSolveDim>(), nullptr);
  EXPECT_NEAR(cost, settings.weights.lookat * (p_t - k.camera.p_world).squaredNorm() +
                        settings.weights.upright * std::pow(k.camera.R_world(2, 1), 2),
              1e-12);
  expect_gradient_matches(
      [&](const SolveVector& v, SolveVector* g) { return lookat_cost(default_model(), settings, look, v, g); },
      c.head<robot::kSolveDim>());
}

// A consistent answer: converged exactly when every residual is within tolerance.
void expect_consistent(const Result& r, const Settings& s, bool lookat) {
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_TRUE(robot::within_limits(default_model(), r.q));
  const Errors& e = r.errors;
  const bool within = e.pos_m <= s.tol_pos_m && e.pos_v <= s.tol_pos_m && e.rot_m <= s.tol_rot_rad &&
                      (lookat ? e.lookat <= s.tol_lookat_m && e.upright <= s.tol_upright : e.rot_v <= s.tol_rot_rad);
  EXPECT_EQ(r.status == Status::converged, within);
  EXPECT_NE(r.status, Status::invalid_input);
}

TEST(IkSolver, ConvergesFromFarSeedsInBothModes) {
  // Seeds up to ~1 rad per joint away from the goal. A local solver cannot
  // promise the global optimum from everywhere; it must get there nearly
  // always and say so honestly when it does not.
  std::mt19937 rng(12);
  Solver solver(default_model());
  int converged_lookat = 0, converged_ee = 0;
  const int trials = 40;
  for (int trial = 0; trial < trials; ++trial) {
    const Config& goal = lookat_goals()[trial];
    const Config seed = perturbed_home(rng, 0.5);
    const Result look = solver.solve(lookat_target_of(goal), seed);
    expect_consistent(look, solver.settings(), true);
    converged_lookat += look.status == Status::converged;
    const Result ee = solver.solve(ee_target_of(goal), seed);
    expect_consistent(ee, solver.settings(), false);
    converged_ee += ee.status == Status::converged;
    EXPECT_GT(look.iterations, 0);
  }
  EXPECT_GE(converged_lookat, trials * 9 / 10);
  EXPECT_GE(converged_ee, trials * 9 / 10);
}

TEST(IkSolver, ConvergesFromNearbySeeds) {
  std::mt19937 rng(15);
  Solver solver(default_model());
  for (int trial = 0; trial < 30; ++trial) {
    const Config& goal = lookat_goals()[trial];
    Config seed = goal;
    for (int i = 0; i < robot::kSolveDim; ++i) seed[i] += std::uniform_real_distribution<double>(-0.1, 0.1)(rng);
    seed = robot::clamp_to_limits(default_model(), seed);
    const Result look = solver.solve(lookat_target_of(goal), seed);
    EXPECT_EQ(look.status, Status::converged) << "trial " << trial;
    EXPECT_LT(look.errors.pos_m, 1e-4);
    EXPECT_LT(look.errors.rot_m, 1e-3);
    EXPECT_LT(look.errors.pos_v, 1e-4);
    EXPECT_LT(look.errors.lookat, 1e-3);
    EXPECT_LT(look.errors.upright, 1e-3);
    const Result ee = solver.solve(ee_target_of(goal), seed);
    EXPECT_EQ(ee.status, Status::converged) << "trial " << trial;
    EXPECT_LT(ee.errors.rot_v, 1e-3);
  }
}

TEST(IkSolver, TheGripperArmAloneReachesItsTargetAndTheCameraStays) {
  std::mt19937 rng(31);
  Solver solver(default_model());
  int converged = 0;
  for (int trial = 0; trial < 20; ++trial) {
    // The TCP target of one configuration near home (reachable by
    // construction), solved from another with the camera arm elsewhere.
    const Config goal = perturbed_home(rng, 0.4);
    const Config start = perturbed_home(rng, 0.4);
    const robot::Kinematics k = robot::forward_kinematics(default_model(), goal);
    const Result r = solver.solve_gripper_arm(k.tcp.p_world, k.tcp.R_world, start);
    const int view = robot::arm_offset(robot::Arm::viewpoint);
    EXPECT_EQ(r.q.segment<robot::kArmDofs>(view), start.segment<robot::kArmDofs>(view));
    EXPECT_EQ(r.q[robot::kGripper], start[robot::kGripper]);
    converged += r.status == Status::converged;
    if (r.status == Status::converged) {
      const robot::Kinematics reached = robot::forward_kinematics(default_model(), r.q);
      EXPECT_LT((reached.tcp.p_world - k.tcp.p_world).norm(), 1e-4);
      EXPECT_LT(geometry::rotation_angle(reached.tcp.R_world, k.tcp.R_world), 1e-3);
    }
  }
  EXPECT_GE(converged, 19);
}

TEST(IkSolver, GripperPassesThrough) {
  Solver solver(default_model());
  Config start = default_model().home;
  start[robot::kGripper] = 0.031;
  const Result r = solver.solve(lookat_target_of(default_model().home), start);
  EXPECT_EQ(r.q[robot::kGripper], 0.031);
}

TEST(IkSolver, UnreachableTargetGivesBestEffortWithinLimits) {
  Solver solver(default_model());
  const LookAtTarget far{Vec3(3.0, 0.0, 0.2), Mat3::Identity(), Vec3(0.3, 0.0, 0.5)};
  const Result r = solver.solve(far, default_model().home);
  EXPECT_EQ(r.status, Status::not_converged);
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_TRUE(robot::within_limits(default_model(), r.q));
  // Best effort: the gripper got closer to the target than it started.
  const double start_distance = (robot::forward_kinematics(default_model(), default_model().home).tcp.p_world - far.p_m).norm();
  EXPECT_LT(r.errors.pos_m, start_distance - 0.1);
  const EeTarget far_ee{Vec3(0, 0, 0.2), Mat3::Identity(), Vec3(0, 5, 0), Mat3::Identity()};
  const Result e = solver.solve(far_ee, default_model().home);
  EXPECT_EQ(e.status, Status::not_converged);
  EXPECT_TRUE(robot::within_limits(default_model(), e.q));
  EXPECT_LT(e.errors.pos_m, 1e-4);  // the gripper half is reachable and solved
}

TEST(IkSolver, NanOrInfiniteInputIsInvalidAndGivesNoNan) {
  Solver solver(default_model());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  LookAtTarget bad = lookat_target_of(default_model().home);
  bad.p_m.x() = nan;
  Result r = solver.solve(bad, default_model().home);
  EXPECT_EQ(r.status, Status::invalid_input);
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_EQ(r.q, default_model().home);

  EeTarget bad_ee = ee_target_of(default_model().home);
  bad_ee.R_v(1, 1) = inf;
  r = solver.solve(bad_ee, default_model().home);
  EXPECT_EQ(r.status, Status::invalid_input);
  EXPECT_TRUE(r.q.allFinite());

  Config bad_start = default_model().home;
  bad_start[3] = inf;
  bad_start[10] = nan;
  r = solver.solve(lookat_target_of(default_model().home), bad_start);
  EXPECT_EQ(r.status, Status::invalid_input);
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_TRUE(robot::within_limits(default_model(), r.q));
}

TEST(IkSolver, StartOutsideTheLimitsIsClampedFirst) {
  Solver solver(default_model());
  Config start = default_model().home;
  start[robot::kManipRail] = 2.0;  // clamped to the end of the rail
  start[1] = 7.0;                   // clamped to 2 pi: the same pose as 0
  const Result r = solver.solve(lookat_target_of(default_model().home), start);
  EXPECT_TRUE(robot::within_limits(default_model(), r.q));
  EXPECT_EQ(r.status, Status::converged);
}

TEST(IkSolver, SmoothTargetsGiveSmoothJointsWithoutJumps) {
  Solver solver(default_model());
  Config q = default_model().home;
  const robot::Kinematics k0 = robot::forward_kinematics(default_model(), q);
  for (int step = 0; step < 250; ++step) {
    const double t = step / 50.0;
    const LookAtTarget target{k0.tcp.p_world + Vec3(0.1 * std::sin(t), 0.15 * std::sin(0.7 * t), 0.05 * std::sin(1.3 * t)),
                              geometry::matrix_from_euler(Vec3(0.2 * std::sin(t), 0.0, 0.5 * std::sin(0.5 * t))),
                              k0.camera.p_world + Vec3(0.0, 0.2 * std::sin(0.4 * t), 0.0)};
    const Result r = solver.solve(target, q);
    ASSERT_EQ(r.status, Status::converged) << "step " << step;
    EXPECT_LT((r.q - q).head<robot::kSolveDim>().cwiseAbs().maxCoeff(), 0.05) << "step " << step;
    q = r.q;
  }
}

TEST(IkSolver, VisualTargetOffsetMovesWhereTheCameraLooks) {
  Settings settings;
  settings.lookat_offset = Vec3(0.0, 0.0, -0.15);
  Solver solver(default_model(), settings);
  const LookAtTarget target = lookat_target_of(default_model().home);
  const Result r = solver.solve(target, default_model().home);
  ASSERT_EQ(r.status, Status::converged);
  const robot::Kinematics k = robot::forward_kinematics(default_model(), r.q);
  const Vec3 v = k.tcp.p_world + settings.lookat_offset - k.camera.p_world;
  const Vec3 off_axis = v - v.dot(k.camera.R_world.col(2)) * k.camera.R_world.col(2);
  EXPECT_LT(off_axis.norm(), 1e-3);
}

// The goals' own check, by forward kinematics alone: within limits, the
// optical axis (camera z) through the TCP in front of it, image rows level.
TEST(IkGoals, AreLookAtConfigurations) {
  ASSERT_EQ(lookat_goals().size(), 48u);
  for (const Config& q : lookat_goals()) {
    EXPECT_TRUE(robot::within_limits(default_model(), q));
    const robot::Kinematics k = robot::forward_kinematics(default_model(), q);
    const Vec3 to_tcp = k.tcp.p_world - k.camera.p_world;
    const Vec3 axis = k.camera.R_world.col(2);
    EXPECT_GT(to_tcp.dot(axis), 0.05);
    EXPECT_LT((to_tcp - to_tcp.dot(axis) * axis).norm(), 1e-3);
    EXPECT_LT(std::abs(k.camera.R_world(2, 1)), 1e-3);
  }
}

// From far starts (any joint anywhere within its limits) the warm-started
// solve often misses; the restarts find the goal's target, the same way
// every time, and leave a solve that needed none unchanged.
TEST(IkSolver, RestartsReachWhatTheWarmStartMisses) {
  Settings with;
  with.restarts = kInteractiveRestarts;
  Solver plain(default_model()), restarting(default_model(), with);
  std::mt19937_64 rng(41);
  int plain_solved = 0, restarted_solved = 0;
  const int trials = 24;
  for (int trial = 0; trial < trials; ++trial) {
    Config start = default_model().home;
    for (int i = 0; i < robot::kSolveDim; ++i) {
      start[i] = std::uniform_real_distribution<double>(default_model().lower[i], default_model().upper[i])(rng);
    }
    const LookAtTarget target = lookat_target_of(lookat_goals()[trial]);
    const Result a = plain.solve(target, start);
    const Result b = restarting.solve(target, start);
    plain_solved += a.status == Status::converged;
    restarted_solved += b.status == Status::converged;
    if (a.status == Status::converged) {
      EXPECT_EQ(b.q, a.q);  // no restart needed, none taken
      EXPECT_EQ(b.restarts, 0);
    }
    EXPECT_EQ(restarting.solve(target, start).q, b.q);  // deterministic
    EXPECT_LE(b.cost, a.cost + 1e-12);
  }
  EXPECT_LT(plain_solved, trials);  // the case the restarts are for exists
  EXPECT_GE(restarted_solved, trials - 1) << plain_solved << " without restarts";
}

TEST(IkSolver, FiniteDifferenceGradientsReachTheSameAnswer) {
  Settings settings;
  settings.gradients = Gradients::finite_difference;
  Solver fd(default_model(), settings);
  const Config& goal = lookat_goals()[0];
  const Result r = fd.solve(lookat_target_of(goal), default_model().home);
  EXPECT_EQ(r.status, Status::converged);
  // The same answer as the analytic gradients', not just a converged status:
  // the same poses to the tolerances, and (from the same start) nearly the same joints.
  const Result analytic = Solver(default_model()).solve(lookat_target_of(goal), default_model().home);
  ASSERT_EQ(analytic.status, Status::converged);
  const robot::Kinematics a = robot::forward_kinematics(default_model(), analytic.q);
  const robot::Kinematics f = robot::forward_kinematics(default_model(), r.q);
  EXPECT_LT((a.tcp.p_world - f.tcp.p_world).norm(), 2e-4);
  EXPECT_LT((a.camera.p_world - f.camera.p_world).norm(), 2e-4);
  EXPECT_LT(geometry::log_so3(a.tcp.R_world.transpose() * f.tcp.R_world).norm(), 2e-3);
  EXPECT_LT(geometry::log_so3(a.camera.R_world.transpose() * f.camera.R_world).norm(), 2e-3);
  for (int i = 0; i < robot::kSolveDim; ++i) EXPECT_NEAR(r.q[i], analytic.q[i], 0.02) << "joint " << i;
}

TEST(IkSolver, SameInputSameOutput) {
  Solver a(default_model()), b(default_model());
  const Config& goal = lookat_goals()[1];
  EXPECT_EQ(a.solve(lookat_target_of(goal), default_model().home).q, b.solve(lookat_target_of(goal), default_model().home).q);
}

// The solver works for the model it is given: with the camera mounted 4 cm
// further out on the flange, the camera reaches the target in that robot's
// kinematics, and the same joints put the default robot's camera 4 cm away.
TEST(IkSolver, SolvesForTheRobotItIsGiven) {
  robot::RobotModel longer = default_model();
  longer.p_flange_cam.z() += 0.04;
  Solver solver(longer);
  const Config& goal = lookat_goals()[0];
  const LookAtTarget target = lookat_target_of(goal);
  const Result r = solver.solve(target, default_model().home);
  ASSERT_EQ(r.status, Status::converged);
  const robot::Vec3 p_cam_longer = robot::forward_kinematics(longer, r.q).camera.p_world;
  const robot::Vec3 p_cam_default = robot::forward_kinematics(default_model(), r.q).camera.p_world;
  EXPECT_LT((p_cam_longer - target.p_v).norm(), 1e-3);
  EXPECT_NEAR((p_cam_default - target.p_v).norm(), 0.04, 1e-3);
  // And the default robot's solver lands elsewhere.
  const Result d = Solver(default_model()).solve(target, default_model().home);
  ASSERT_EQ(d.status, Status::converged);
  EXPECT_LT((robot::forward_kinematics(default_model(), d.q).camera.p_world - target.p_v).norm(), 1e-3);
}

}  // namespace
}  // namespace lookat::ik
