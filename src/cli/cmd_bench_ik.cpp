// `lookat bench ik`: IK on a smooth 50 Hz trajectory, warm-started from the
// previous solution, once per mode and gradient kind; then the solve rate on
// reachable targets from random and near starts. Single-threaded.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "geometry/rotation.h"
#include "ik/ik_solver.h"

namespace lookat::cli {
namespace {

using robot::Mat3;
using robot::Vec3;
constexpr double kControlHz = 50.0;

struct Waypoint {
  Vec3 p_m;
  Mat3 R_m;
  Vec3 p_v;
  Mat3 R_v;  // the upright frame looking from p_v at p_m (EE IK's camera target)
};

// The gripper wanders over the table, turning about all three axes; the
// camera moves on an arc on its own side, looking at the gripper.
Waypoint waypoint(int step) {
  const double t = step / kControlHz;
  const auto wave = [t](double period_s) { return std::sin(2 * std::numbers::pi * t / period_s); };
  Waypoint w;
  w.p_m = Vec3(-0.05 + 0.10 * wave(11), 0.15 * wave(17), 0.20 + 0.07 * wave(7));
  w.R_m = geometry::matrix_from_euler(Vec3(0.25 * wave(19), 0.25 * wave(9), 0.6 * wave(13)));
  const double arc = 0.7 * wave(23);
  w.p_v = Vec3(0.32 * std::cos(arc), 0.32 * std::sin(arc), 0.50 + 0.05 * wave(29));
  w.R_v = geometry::look_at_rotation(w.p_m - w.p_v);
  return w;
}

struct Stats {
  int solves = 0;
  double converged_fraction = 0;
  double median_us = 0, p99_us = 0;
  double mean_evaluations = 0;
  double max_pos_err_m = 0, max_rot_err_rad = 0, max_lookat_err_m = 0;
  double max_joint_step_rad = 0, max_rail_step_m = 0;
};

Stats run(bool lookat, ik::Gradients gradients, int steps) {
  ik::Settings settings;
  settings.gradients = gradients;
  settings.restarts = ik::kInteractiveRestarts;
  ik::Solver solver(robot::default_model(), settings);
  const auto solve = [&](const Waypoint& w, const robot::Config& q) {
    return lookat ? solver.solve(ik::LookAtTarget{w.p_m, w.R_m, w.p_v}, q)
                  : solver.solve(ik::EeTarget{w.p_m, w.R_m, w.p_v, w.R_v}, q);
  };
  // Settle on the first waypoint from the home pose (not measured).
  robot::Config q = robot::default_model().home;
  for (int i = 0; i < 5; ++i) q = solve(waypoint(0), q).q;

  Stats s;
  std::vector<double> times;
  times.reserve(steps);
  int converged = 0;
  for (int step = 1; step <= steps; ++step) {
    const Waypoint w = waypoint(step);
    const auto t0 = std::chrono::steady_clock::now();
    const ik::Result r = solve(w, q);
    times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    converged += r.status == ik::Status::converged;
    s.mean_evaluations += r.iterations / static_cast<double>(steps);
    // The look-at residual is measured in both modes: EE IK's camera target looks at the gripper too.
    const ik::Errors look = ik::lookat_errors(solver.model(), settings, {w.p_m, w.R_m, w.p_v}, r.q);
    s.max_pos_err_m = std::max({s.max_pos_err_m, r.errors.pos_m, r.errors.pos_v});
    s.max_rot_err_rad = std::max({s.max_rot_err_rad, r.errors.rot_m, lookat ? 0.0 : r.errors.rot_v});
    s.max_lookat_err_m = std::max(s.max_lookat_err_m, look.lookat);
    for (int j = 0; j < robot::kSolveDim; ++j) {
      const double step_size = std::abs(r.q[j] - q[j]);
      if (j == robot::kManipRail || j == robot::kViewRail) {
        s.max_rail_step_m = std::max(s.max_rail_step_m, step_size);
      } else {
        s.max_joint_step_rad = std::max(s.max_joint_step_rad, step_size);
      }
    }
    q = r.q;
  }
  std::sort(times.begin(), times.end());
  s.solves = steps;
  s.converged_fraction = static_cast<double>(converged) / steps;
  s.median_us = times[times.size() / 2];
  s.p99_us = times[static_cast<size_t>(0.99 * (times.size() - 1))];
  return s;
}

// Solve rate on reachable targets. A configuration drawn near home (up to
// 1 rad a joint, 0.3 m on the rails) gives the target: its TCP pose and
// camera position (and for EE IK the camera's orientation, so the
// configuration itself reaches it). A Look-At target is kept only once a
// many-start solve (kWitnessRestarts) has found a configuration that meets it:
// the drawn one does not look at its own TCP. Then the target is solved from
// a random start (another draw) or a near one (the drawn configuration moved
// by up to 0.05 rad a joint), with and without the restarts.
constexpr int kWitnessRestarts = 400;

struct Reachable {
  bool lookat = false;
  std::string start;
  int restarts = 0;
  int targets = 0, drawn = 0;  // kept targets, and how many were drawn to find them
  double solve_rate = 0, median_us = 0, p99_us = 0;
};

robot::Config draw_near_home(std::mt19937_64& rng, double amount) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  robot::Config c = robot::default_model().home;
  for (int i = 0; i < robot::kSolveDim; ++i) {
    c[i] += amount * u(rng) * ((i == robot::kManipRail || i == robot::kViewRail) ? 0.3 : 1.0);
  }
  return robot::clamp_to_limits(robot::default_model(), c);
}

std::vector<Reachable> run_reachable(bool lookat, int count) {
  std::mt19937_64 rng(lookat ? 71 : 72);
  ik::Settings witness_settings;
  witness_settings.restarts = kWitnessRestarts;
  ik::Solver witness(robot::default_model(), witness_settings);
  struct Case {
    ik::LookAtTarget lookat_target;
    ik::EeTarget ee_target;
    robot::Config random_start, near_start;
  };
  std::vector<Case> cases;
  int drawn = 0;
  while (static_cast<int>(cases.size()) < count && drawn < 20 * count) {
    ++drawn;
    const robot::Config q = draw_near_home(rng, 1.0);
    const robot::Kinematics k = robot::forward_kinematics(robot::default_model(), q);
    Case c{{k.tcp.p_world, k.tcp.R_world, k.camera.p_world},
           {k.tcp.p_world, k.tcp.R_world, k.camera.p_world, k.camera.R_world},
           draw_near_home(rng, 1.0),
           draw_near_home(rng, 0.0)};
    std::uniform_real_distribution<double> small(-0.05, 0.05);
    c.near_start = q;
    for (int i = 0; i < robot::kSolveDim; ++i) c.near_start[i] += small(rng);
    c.near_start = robot::clamp_to_limits(robot::default_model(), c.near_start);
    if (lookat && witness.solve(c.lookat_target, robot::default_model().home).status != ik::Status::converged) continue;
    cases.push_back(c);
  }
  std::vector<Reachable> out;
  for (const char* start : {"random", "near"}) {
    for (int restarts : {0, ik::kInteractiveRestarts}) {
      ik::Settings settings;
      settings.restarts = restarts;
      ik::Solver solver(robot::default_model(), settings);
      std::vector<double> times;
      int solved = 0;
      for (const Case& c : cases) {
        const robot::Config& q0 = std::string(start) == "random" ? c.random_start : c.near_start;
        const auto t0 = std::chrono::steady_clock::now();
        const ik::Result r = lookat ? solver.solve(c.lookat_target, q0) : solver.solve(c.ee_target, q0);
        times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
        solved += r.status == ik::Status::converged;
      }
      std::sort(times.begin(), times.end());
      Reachable r{lookat, start, restarts, static_cast<int>(cases.size()), drawn};
      if (!times.empty()) {
        r.solve_rate = static_cast<double>(solved) / times.size();
        r.median_us = times[times.size() / 2];
        r.p99_us = times[static_cast<size_t>(0.99 * (times.size() - 1))];
      }
      out.push_back(r);
    }
  }
  return out;
}

}  // namespace

void add_bench_ik_command(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand(
      "ik",
      "IK on a deterministic 50 Hz trajectory (the gripper moves and turns over the table, the camera\n"
      "moves on an arc), warm-started from the previous solution; Look-At and EE IK, analytic and\n"
      "finite-difference gradients; then the solve rate on reachable targets from random and near starts,\n"
      "with and without restarts. One thread.");
  auto json_out = std::make_shared<bool>(false);
  auto steps = std::make_shared<int>(10000);
  auto targets = std::make_shared<int>(200);
  cmd->add_flag("--json", *json_out, "print one JSON object per run instead of a table");
  cmd->add_option("--steps", *steps, "trajectory length in control steps")->capture_default_str()->check(
      CLI::PositiveNumber);
  cmd->add_option("--targets", *targets, "reachable targets for the solve-rate runs")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->callback([&action, json_out, steps, targets] {
    action = [json_out, steps, targets] {
      if (!*json_out) {
        std::cout << "IK on a " << *steps << "-step 50 Hz trajectory, warm-started, 1 thread\n"
                  << std::left << std::setw(8) << "mode" << std::setw(19) << "gradients" << std::right
                  << std::setw(10) << "converged" << std::setw(12) << "median_us" << std::setw(10) << "p99_us" << std::setw(7) << "evals"
                  << std::setw(13) << "max_pos_mm" << std::setw(14) << "max_rot_mrad" << std::setw(16)
                  << "max_lookat_mm" << std::setw(15) << "max_step_rad" << "\n";
      }
      for (ik::Gradients gradients : {ik::Gradients::analytic, ik::Gradients::finite_difference}) {
        for (bool lookat : {true, false}) {
          const Stats s = run(lookat, gradients, *steps);
          const char* mode = lookat ? "lookat" : "ee";
          const char* kind = gradients == ik::Gradients::analytic ? "analytic" : "finite_difference";
          if (*json_out) {
            std::cout << nlohmann::json{{"mode", mode},
                                        {"gradients", kind},
                                        {"threads", 1},
                                        {"solves", s.solves},
                                        {"converged_fraction", s.converged_fraction},
                                        {"median_us", s.median_us},
                                        {"p99_us", s.p99_us},
                                        {"mean_evaluations", s.mean_evaluations},
                                        {"max_pos_err_m", s.max_pos_err_m},
                                        {"max_rot_err_rad", s.max_rot_err_rad},
                                        {"max_lookat_err_m", s.max_lookat_err_m},
                                        {"max_joint_step_rad", s.max_joint_step_rad},
                                        {"max_rail_step_m", s.max_rail_step_m}}
                             .dump()
                      << std::endl;
          } else {
            std::cout << std::left << std::setw(8) << mode << std::setw(19) << kind << std::right << std::fixed
                      << std::setprecision(4) << std::setw(10) << s.converged_fraction << std::setprecision(1)
                      << std::setw(12) << s.median_us << std::setw(10) << s.p99_us << std::setw(7) << s.mean_evaluations << std::setprecision(4)
                      << std::setw(13) << s.max_pos_err_m * 1e3 << std::setw(14) << s.max_rot_err_rad * 1e3
                      << std::setw(16) << s.max_lookat_err_m * 1e3 << std::setw(15) << s.max_joint_step_rad
                      << std::endl;
          }
        }
      }
      if (!*json_out) {
        std::cout << "\nSolve rate on reachable targets (drawn near home; Look-At ones kept once a " << kWitnessRestarts
                  << "-restart solve met them), 1 thread\n"
                  << std::left << std::setw(8) << "mode" << std::setw(8) << "start" << std::right << std::setw(10)
                  << "restarts" << std::setw(9) << "targets" << std::setw(12) << "solve_rate" << std::setw(12)
                  << "median_us" << std::setw(10) << "p99_us" << "\n";
      }
      for (bool lookat : {true, false}) {
        for (const Reachable& r : run_reachable(lookat, *targets)) {
          const char* mode = lookat ? "lookat" : "ee";
          if (*json_out) {
            std::cout << nlohmann::json{{"bench", "reachable"},
                                        {"mode", mode},
                                        {"start", r.start},
                                        {"restarts", r.restarts},
                                        {"threads", 1},
                                        {"targets", r.targets},
                                        {"targets_drawn", r.drawn},
                                        {"solve_rate", r.solve_rate},
                                        {"median_us", r.median_us},
                                        {"p99_us", r.p99_us}}
                             .dump()
                      << std::endl;
          } else {
            std::cout << std::left << std::setw(8) << mode << std::setw(8) << r.start << std::right << std::setw(10)
                      << r.restarts << std::setw(9) << r.targets << std::fixed << std::setprecision(4)
                      << std::setw(12) << r.solve_rate << std::setprecision(1) << std::setw(12) << r.median_us
                      << std::setw(10) << r.p99_us << std::endl;
          }
        }
      }
      return 0;
    };
  });
}

}  // namespace lookat::cli
