// `lookat bench ik`: IK on a smooth 50 Hz trajectory, warm-started from the
// previous solution, once per mode and gradient kind. Single-threaded.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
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

}  // namespace

void add_bench_ik_command(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand(
      "ik",
      "IK on a deterministic 50 Hz trajectory (the gripper moves and turns over the table, the camera\n"
      "moves on an arc), warm-started from the previous solution; Look-At and EE IK, analytic and\n"
      "finite-difference gradients. One thread.");
  auto json_out = std::make_shared<bool>(false);
  auto steps = std::make_shared<int>(10000);
  cmd->add_flag("--json", *json_out, "print one JSON object per run instead of a table");
  cmd->add_option("--steps", *steps, "trajectory length in control steps")->capture_default_str()->check(
      CLI::PositiveNumber);
  cmd->callback([&action, json_out, steps] {
    action = [json_out, steps] {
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
      return 0;
    };
  });
}

}  // namespace lookat::cli
