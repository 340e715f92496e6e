// The tcp_constrained formulation (ik_solver.h): the TCP pose as a constraint, the
// camera's terms the objective; its statuses; the time limit; KDL's chain.
#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <random>
#include <stdexcept>

#include "geometry/rotation.h"
#include "ik/ik_solver.h"
#include "ik/kdl_reference.h"
#include "robot/kinematics.h"

namespace lookat::ik {
namespace {

using robot::default_model;

Config drawn_within_limits(std::mt19937_64& rng) {
  Config c = default_model().home;
  for (int i = 0; i < robot::kSolveDim; ++i) {
    c[i] = std::uniform_real_distribution<double>(default_model().lower[i], default_model().upper[i])(rng);
  }
  return c;
}

LookAtTarget lookat_target_of(const Config& c) {
  const robot::Kinematics k = robot::forward_kinematics(default_model(), c);
  return {k.tcp.p_world, k.tcp.R_world, k.camera.p_world};
}

Settings constrained(int restarts = kInteractiveRestarts) {
  Settings s;
  s.formulation = Formulation::tcp_constrained;
  s.restarts = restarts;
  return s;
}

TEST(IkConstrained, HoldsTheTcpWhereTheWeightedModeTradesIt) {
  // Targets from any configuration: its TCP pose and camera position, where
  // the camera often cannot also look at the TCP. The weighted objective then
  // gives up some TCP accuracy for the look-at terms; the constraint never does.
  Solver weighted(default_model(), [] { Settings s; s.restarts = kInteractiveRestarts; return s; }());
  Solver held(default_model(), constrained());
  std::mt19937_64 rng(5);
  int weighted_tcp_misses = 0, camera_misses = 0;
  for (int i = 0; i < 40; ++i) {
    const LookAtTarget target = lookat_target_of(drawn_within_limits(rng));
    const Config start = drawn_within_limits(rng);
    const Result w = weighted.solve(target, start);
    const Result c = held.solve(target, start);
    weighted_tcp_misses += w.errors.pos_m > 1e-4 || w.errors.rot_m > 1e-3;
    ASSERT_TRUE(c.status == Status::converged || c.status == Status::camera_unreachable)
        << i << ": " << status_name(c.status);
    EXPECT_LE(c.errors.pos_m, 1e-4) << i;
    EXPECT_LE(c.errors.rot_m, 1e-3) << i;
    EXPECT_TRUE(robot::within_limits(default_model(), c.q));
    camera_misses += c.status == Status::camera_unreachable;
  }
  EXPECT_GT(weighted_tcp_misses, 0);  // else this test shows nothing
  EXPECT_GT(camera_misses, 0);
}

TEST(IkConstrained, ReachesLookAtTargetsThatHaveASolutionFromRandomStarts) {
  // A drawn configuration's camera turned to look at its TCP is a witness; its FK is the target.
  Solver held(default_model(), constrained(200));
  std::mt19937_64 rng(6);
  int targets = 0;
  while (targets < 25) {
    const Config q = drawn_within_limits(rng);
    const Result witness = held.solve(lookat_target_of(q), q);
    if (witness.status != Status::converged) continue;
    ++targets;
    const Result r = held.solve(lookat_target_of(witness.q), drawn_within_limits(rng));
    EXPECT_EQ(r.status, Status::converged) << targets;
    EXPECT_LE(r.errors.pos_m, 1e-4);
    EXPECT_LE(r.errors.lookat, 1e-3);
  }
}

TEST(IkConstrained, SmoothTrajectoryMatchesTheWeightedModesAccuracy) {
  Solver weighted(default_model());
  Solver held(default_model(), constrained(0));
  const robot::Kinematics k0 = robot::forward_kinematics(default_model(), default_model().home);
  Config q_w = default_model().home, q_c = q_w;
  for (int step = 0; step < 200; ++step) {
    const double t = step / 50.0;
    const LookAtTarget target{k0.tcp.p_world + Vec3(0.1 * std::sin(t), 0.15 * std::sin(0.7 * t), 0.05 * std::sin(1.3 * t)),
                              geometry::matrix_from_euler(Vec3(0.2 * std::sin(t), 0.0, 0.5 * std::sin(0.5 * t))),
                              k0.camera.p_world + Vec3(0.0, 0.2 * std::sin(0.4 * t), 0.0)};
    const Result w = weighted.solve(target, q_w);
    const Result c = held.solve(target, q_c);
    ASSERT_EQ(c.status, Status::converged) << step;
    // Both stop at stop_cost (1e-10): about 1e-5 m.
    EXPECT_LT(c.errors.pos_m, 2e-5) << step;
    EXPECT_LT(c.errors.lookat, 2e-5) << step;
    EXPECT_LT((c.q - q_c).head<robot::kSolveDim>().cwiseAbs().maxCoeff(), 0.05) << step;
    EXPECT_LT((c.q - w.q).head<robot::kSolveDim>().cwiseAbs().maxCoeff(), 1e-2) << step;
    q_w = w.q;
    q_c = c.q;
  }
}

TEST(IkConstrained, EachMissSaysWhichPartMissed) {
  Solver held(default_model(), constrained(8));
  const Config home = default_model().home;
  const LookAtTarget reachable = lookat_target_of(home);

  LookAtTarget far_tcp = reachable;
  far_tcp.p_m = Vec3(3.0, 0.0, 0.2);
  Result r = held.solve(far_tcp, home);
  EXPECT_EQ(r.status, Status::tcp_unreachable);
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_TRUE(robot::within_limits(default_model(), r.q));

  LookAtTarget far_camera = reachable;
  far_camera.p_v = Vec3(0.0, 0.0, 3.0);
  r = held.solve(far_camera, home);
  EXPECT_EQ(r.status, Status::camera_unreachable);
  EXPECT_LE(r.errors.pos_m, 1e-4);  // the TCP is held all the same

  LookAtTarget camera_on_tcp = reachable;
  camera_on_tcp.p_v = camera_on_tcp.p_m;
  r = held.solve(camera_on_tcp, home);
  EXPECT_EQ(r.status, Status::camera_at_target);
  EXPECT_EQ(status_name(r.status), "camera_at_target");

  LookAtTarget nan_target = reachable;
  nan_target.p_v.y() = std::numeric_limits<double>::quiet_NaN();
  r = held.solve(nan_target, home);
  EXPECT_EQ(r.status, Status::invalid_input);
  EXPECT_EQ(r.q, home);

  const robot::Kinematics k = robot::forward_kinematics(default_model(), home);
  const EeTarget far_ee{k.tcp.p_world, k.tcp.R_world, Vec3(0, 5, 0), k.camera.R_world};
  r = held.solve(far_ee, home);
  EXPECT_EQ(r.status, Status::camera_unreachable);
  EXPECT_LE(r.errors.pos_m, 1e-4);
}

TEST(IkConstrained, TheTimeLimitEndsRestartsOnAnUnreachableTarget) {
  Settings s = constrained(1 << 30);  // restarts alone would run for hours
  s.time_limit_us = 3000;
  Solver held(default_model(), s);
  LookAtTarget far = lookat_target_of(default_model().home);
  far.p_m = Vec3(3.0, 0.0, 0.2);
  const auto t0 = std::chrono::steady_clock::now();
  const Result r = held.solve(far, default_model().home);
  const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, Status::tcp_unreachable);
  // Without the limit the restarts would run for hours; how many fit in 3 ms
  // depends on the machine (none under AddressSanitizer), so only the end is checked.
  EXPECT_LT(r.restarts, 1 << 30);
  EXPECT_LT(wall_ms, 1000.0);  // a limit of 3 ms; generous for a loaded machine
}

TEST(IkConstrained, FormulationsHaveNames) {
  EXPECT_EQ(formulation_from_name("weighted"), Formulation::weighted);
  EXPECT_EQ(formulation_from_name(formulation_name(Formulation::tcp_constrained)), Formulation::tcp_constrained);
  try {
    formulation_from_name("strict");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("weighted or tcp_constrained"), std::string::npos) << e.what();
  }
}

TEST(IkKdl, ChainHasOurForwardKinematics) {
  KdlGripperArmSolver kdl(default_model(), 1e-5, 5000);
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20; ++i) {
    const Config c = drawn_within_limits(rng);
    const robot::FramePose ours = robot::forward_kinematics(default_model(), c).tcp;
    const robot::FramePose theirs = kdl.tcp_pose(c);
    EXPECT_LT((ours.p_world - theirs.p_world).norm(), 1e-12) << i;
    EXPECT_LT((ours.R_world - theirs.R_world).norm(), 1e-12) << i;
  }
}

TEST(IkKdl, SolvesAReachablePoseFromANearStartWithinLimits) {
  KdlGripperArmSolver kdl(default_model(), 1e-5, 5000);
  const Config home = default_model().home;
  Config goal = home;
  goal[2] += 0.1;
  goal[4] -= 0.1;
  const robot::FramePose tcp = robot::forward_kinematics(default_model(), goal).tcp;
  const Result r = kdl.solve(tcp.p_world, tcp.R_world, home);
  EXPECT_EQ(r.status, Status::converged);
  EXPECT_LT(r.errors.pos_m, 2e-5);
  EXPECT_TRUE(robot::within_limits(default_model(), r.q));
  EXPECT_EQ(r.q.tail<9>(), home.tail<9>());  // the viewpoint arm and gripper stay
}

}  // namespace
}  // namespace lookat::ik
