// `lookat bench ik`: IK on a smooth 50 Hz trajectory, warm-started from the
// previous solution, once per IK, formulation and gradient kind; then TRAC-IK's
// protocol on random reachable targets beside KDL. Single-threaded.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "base/cpu.h"
#include "cli/commands.h"
#include "geometry/rotation.h"
#include "ik/ik_solver.h"
#include "ik/kdl_reference.h"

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

Stats run(bool lookat, ik::Formulation formulation, ik::Gradients gradients, int steps) {
  ik::Settings settings;
  settings.formulation = formulation;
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
    // The look-at residual is measured by both IKs: EE IK's camera target looks at the gripper too.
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

// TRAC-IK's protocol (Beeson and Ames 2015): random reachable targets, each
// solved once under a 5 ms cap; reach and time. A target is the FK of a
// configuration drawn uniformly within the joint limits; the solve starts
// from another such draw ("random") or from the target's configuration moved
// by up to kPerturbation a joint ("perturbed"). Reached: each component of
// the TCP's position and rotation error within 1e-5 (m, rad), as TRAC-IK
// counts; the camera's position within 1e-4 m, and its view axis within 1
// degree of the TCP and its image upright within 1 degree (Look-At IK) or its
// orientation within 1 degree (EE IK). The solvers run with restarts until the
// cap and with these tolerances; the study keeps its own budget (no restarts).
constexpr double kDefaultCapMs = 5;  // TRAC-IK's
constexpr double kPoseTolerance = 1e-5;
constexpr double kCameraTolerance = 1e-4;
constexpr double kViewTolerance = std::numbers::pi / 180.0;
constexpr double kPerturbation = 0.05;

ik::Settings protocol_settings(ik::Formulation formulation, double cap_us) {
  ik::Settings s;
  s.formulation = formulation;
  s.restarts = 1 << 20;  // the cap ends them
  s.time_limit_us = cap_us;
  s.stop_cost = 1e-14;
  s.tol_pos_m = kPoseTolerance;
  s.tol_rot_rad = kPoseTolerance;
  s.tol_camera_pos_m = kCameraTolerance;
  s.tol_lookat_m = std::numeric_limits<double>::infinity();
  s.tol_view_rad = kViewTolerance;
  s.tol_upright = std::sin(kViewTolerance);
  return s;
}

bool pose_reached(const robot::FramePose& f, const Vec3& p, const Mat3& R) {
  return (f.p_world - p).cwiseAbs().maxCoeff() <= kPoseTolerance &&
         geometry::log_so3(R * f.R_world.transpose()).cwiseAbs().maxCoeff() <= kPoseTolerance;
}

enum class Problem { gripper_arm, ee, lookat_known, lookat_general };
const char* problem_name(Problem p) {
  switch (p) {
    case Problem::gripper_arm: return "gripper_arm";
    case Problem::ee: return "ee";
    case Problem::lookat_known: return "lookat_known";
    case Problem::lookat_general: return "lookat_general";
  }
  return "?";
}

struct ProtocolCase {
  robot::Kinematics target;  // FK of the target's configuration
  robot::Config random_start, perturbed_start;
};

robot::Config draw_within_limits(std::mt19937_64& rng) {
  const robot::RobotModel& m = robot::default_model();
  robot::Config c = m.home;
  for (int i = 0; i < robot::kSolveDim; ++i) c[i] = std::uniform_real_distribution<double>(m.lower[i], m.upper[i])(rng);
  return c;
}

robot::Config perturbed(const robot::Config& q, std::mt19937_64& rng) {
  robot::Config c = q;
  std::uniform_real_distribution<double> small(-kPerturbation, kPerturbation);
  for (int i = 0; i < robot::kSolveDim; ++i) c[i] += small(rng);
  return robot::clamp_to_limits(robot::default_model(), c);
}

// Look-At targets with a known solution: a drawn configuration's camera is
// turned to look at its TCP by a tcp_constrained solve from it (the TCP is
// already met, the camera stays where it is); the configuration it converges
// to is the witness, and the target is the witness's FK. Draws whose solve
// misses are skipped and counted.
struct Cases {
  std::vector<ProtocolCase> cases;
  int drawn = 0;
};

Cases protocol_cases(Problem problem, int count, double cap_us) {
  const robot::RobotModel& model = robot::default_model();
  std::mt19937_64 rng(1000 + static_cast<int>(problem));
  ik::Settings witness_settings = protocol_settings(ik::Formulation::tcp_constrained, 4 * cap_us);
  ik::Solver witness(model, witness_settings);
  Cases out;
  while (static_cast<int>(out.cases.size()) < count && out.drawn < 20 * count) {
    ++out.drawn;
    robot::Config q = draw_within_limits(rng);
    const robot::Config random_start = draw_within_limits(rng);
    if (problem == Problem::lookat_known) {
      const robot::Kinematics k = robot::forward_kinematics(model, q);
      const ik::Result r = witness.solve(ik::LookAtTarget{k.tcp.p_world, k.tcp.R_world, k.camera.p_world}, q);
      if (r.status != ik::Status::converged) continue;
      q = r.q;
    }
    out.cases.push_back({robot::forward_kinematics(model, q), random_start, perturbed(q, rng)});
  }
  return out;
}

struct ProtocolRow {
  Problem problem;
  std::string solver, start;
  int targets = 0, drawn = 0;
  double reach = 0, mean_us = 0, median_us = 0, p99_us = 0;
};

using SolveFn = std::function<robot::Config(const robot::Kinematics& target, const robot::Config& start)>;

ProtocolRow run_protocol(Problem problem, const std::string& solver_name, const SolveFn& solve, const Cases& cases,
                         bool perturbed_start) {
  const robot::RobotModel& model = robot::default_model();
  const ik::Settings look = protocol_settings(ik::Formulation::tcp_constrained, 0);
  std::vector<double> times;
  int reached = 0;
  for (const ProtocolCase& c : cases.cases) {
    const auto t0 = std::chrono::steady_clock::now();
    const robot::Config q = solve(c.target, perturbed_start ? c.perturbed_start : c.random_start);
    times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    const robot::Kinematics k = robot::forward_kinematics(model, q);
    bool ok = robot::within_limits(model, q) && pose_reached(k.tcp, c.target.tcp.p_world, c.target.tcp.R_world);
    if (problem == Problem::ee) {
      ok = ok && (k.camera.p_world - c.target.camera.p_world).norm() <= kCameraTolerance &&
           geometry::rotation_angle(k.camera.R_world, c.target.camera.R_world) <= kViewTolerance;
    }
    if (problem == Problem::lookat_known || problem == Problem::lookat_general) {
      const ik::Errors e = ik::lookat_errors(model, look, {c.target.tcp.p_world, c.target.tcp.R_world, c.target.camera.p_world}, q);
      ok = ok && e.pos_v <= kCameraTolerance && e.view_angle <= kViewTolerance && e.upright <= std::sin(kViewTolerance);
    }
    reached += ok;
  }
  ProtocolRow row{problem, solver_name, perturbed_start ? "perturbed" : "random",
                  static_cast<int>(cases.cases.size()), cases.drawn};
  if (times.empty()) return row;
  row.reach = static_cast<double>(reached) / times.size();
  for (double t : times) row.mean_us += t / times.size();
  std::sort(times.begin(), times.end());
  row.median_us = times[times.size() / 2];
  row.p99_us = times[static_cast<size_t>(0.99 * (times.size() - 1))];
  return row;
}

std::vector<ProtocolRow> run_protocol_all(int count, double cap_us,
                                          const std::function<void(const ProtocolRow&)>& report) {
  const robot::RobotModel& model = robot::default_model();
  std::vector<ProtocolRow> rows;
  for (Problem problem : {Problem::gripper_arm, Problem::ee, Problem::lookat_known, Problem::lookat_general}) {
    const Cases cases = protocol_cases(problem, count, cap_us);
    std::vector<std::pair<std::string, SolveFn>> solvers;
    for (ik::Formulation formulation : {ik::Formulation::weighted, ik::Formulation::tcp_constrained}) {
      auto solver = std::make_shared<ik::Solver>(model, protocol_settings(formulation, cap_us));
      SolveFn fn;
      if (problem == Problem::gripper_arm) {
        if (formulation == ik::Formulation::weighted) continue;  // the weighted gripper-arm solve takes no restarts
        fn = [solver](const robot::Kinematics& t, const robot::Config& q) {
          return solver->solve_gripper_arm(t.tcp.p_world, t.tcp.R_world, q).q;
        };
      } else if (problem == Problem::ee) {
        fn = [solver](const robot::Kinematics& t, const robot::Config& q) {
          return solver->solve(ik::EeTarget{t.tcp.p_world, t.tcp.R_world, t.camera.p_world, t.camera.R_world}, q).q;
        };
      } else {
        fn = [solver](const robot::Kinematics& t, const robot::Config& q) {
          return solver->solve(ik::LookAtTarget{t.tcp.p_world, t.tcp.R_world, t.camera.p_world}, q).q;
        };
      }
      solvers.emplace_back(std::string("lookat ") + std::string(ik::formulation_name(formulation)), fn);
    }
    if (problem == Problem::gripper_arm) {
      auto kdl = std::make_shared<ik::KdlGripperArmSolver>(model, kPoseTolerance, cap_us);
      solvers.emplace_back("kdl nr_jl", [kdl](const robot::Kinematics& t, const robot::Config& q) {
        return kdl->solve(t.tcp.p_world, t.tcp.R_world, q).q;
      });
    }
    for (const auto& [name, fn] : solvers) {
      for (bool perturbed_start : {false, true}) {
        rows.push_back(run_protocol(problem, name, fn, cases, perturbed_start));
        report(rows.back());
      }
    }
  }
  return rows;
}

nlohmann::json cpu_json() {
  return {{"model", base::this_cpu().model}, {"features", base::this_cpu().features}};
}

}  // namespace

void add_bench_ik_command(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand(
      "ik",
      "IK on a deterministic 50 Hz trajectory (the gripper moves and turns over the table, the camera\n"
      "moves on an arc), warm-started from the previous solution: Look-At and EE IK, weighted and\n"
      "tcp_constrained formulations, analytic and finite-difference gradients. Then TRAC-IK's protocol: random\n"
      "reachable targets (gripper arm alone, beside KDL's NR_JL; EE; Look-At with a known solution and\n"
      "general), random and perturbed starts, tolerance 1e-5 on the TCP, a 5 ms cap (--cap-ms). One thread.");
  auto json_out = std::make_shared<bool>(false);
  auto steps = std::make_shared<int>(10000);
  auto targets = std::make_shared<int>(10000);
  auto cap_ms = std::make_shared<double>(kDefaultCapMs);
  cmd->add_flag("--json", *json_out, "print one JSON object per run instead of a table");
  cmd->add_option("--steps", *steps, "trajectory length in control steps (0: no trajectory runs)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--targets", *targets, "targets per problem of TRAC-IK's protocol (0: no protocol runs)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--cap-ms", *cap_ms, "the protocol's time cap per solve (TRAC-IK's: 5)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->callback([&action, json_out, steps, targets, cap_ms] {
    action = [json_out, steps, targets, cap_ms] {
      const double cap_us = *cap_ms * 1000.0;
      if (!*json_out) std::cout << "CPU: " << base::this_cpu().model << "\n";
      if (*steps > 0 && !*json_out) {
        std::cout << "IK on a " << *steps << "-step 50 Hz trajectory, warm-started, 1 thread\n"
                  << std::left << std::setw(8) << "ik" << std::setw(17) << "formulation" << std::setw(19) << "gradients"
                  << std::right << std::setw(10) << "converged" << std::setw(12) << "median_us" << std::setw(10)
                  << "p99_us" << std::setw(7) << "evals" << std::setw(13) << "max_pos_mm" << std::setw(14)
                  << "max_rot_mrad" << std::setw(16) << "max_lookat_mm" << std::setw(15) << "max_step_rad" << "\n";
      }
      if (*steps > 0) {
        for (ik::Gradients gradients : {ik::Gradients::analytic, ik::Gradients::finite_difference}) {
          for (ik::Formulation formulation : {ik::Formulation::weighted, ik::Formulation::tcp_constrained}) {
            for (bool lookat : {true, false}) {
              const Stats s = run(lookat, formulation, gradients, *steps);
              const char* ik_name = lookat ? "lookat" : "ee";
              const std::string formulation_name(ik::formulation_name(formulation));
              const char* kind = gradients == ik::Gradients::analytic ? "analytic" : "finite_difference";
              if (*json_out) {
                std::cout << nlohmann::json{{"bench", "trajectory"},
                                            {"ik", ik_name},
                                            {"formulation", formulation_name},
                                            {"gradients", kind},
                                            {"threads", 1},
                                            {"cpu", cpu_json()},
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
                std::cout << std::left << std::setw(8) << ik_name << std::setw(17) << formulation_name << std::setw(19)
                          << kind << std::right << std::fixed << std::setprecision(4) << std::setw(10)
                          << s.converged_fraction << std::setprecision(1) << std::setw(12) << s.median_us
                          << std::setw(10) << s.p99_us << std::setw(7) << s.mean_evaluations << std::setprecision(4)
                          << std::setw(13) << s.max_pos_err_m * 1e3 << std::setw(14) << s.max_rot_err_rad * 1e3
                          << std::setw(16) << s.max_lookat_err_m * 1e3 << std::setw(15) << s.max_joint_step_rad
                          << std::endl;
              }
            }
          }
        }
      }
      if (*targets == 0) return 0;
      if (!*json_out) {
        std::cout << "\nTRAC-IK's protocol: " << *targets << " random reachable targets per problem, " << *cap_ms
                  << " ms cap, "
                  << "TCP within 1e-5, 1 thread\n"
                  << std::left << std::setw(16) << "problem" << std::setw(24) << "solver" << std::setw(11) << "start"
                  << std::right << std::setw(9) << "targets" << std::setw(9) << "reach" << std::setw(10) << "mean_us"
                  << std::setw(11) << "median_us" << std::setw(10) << "p99_us" << "\n";
      }
      run_protocol_all(*targets, cap_us, [&](const ProtocolRow& r) {
        if (*json_out) {
          std::cout << nlohmann::json{{"bench", "protocol"},
                                      {"problem", problem_name(r.problem)},
                                      {"solver", r.solver},
                                      {"start", r.start},
                                      {"threads", 1},
                                      {"cpu", cpu_json()},
                                      {"cap_us", cap_us},
                                      {"targets", r.targets},
                                      {"targets_drawn", r.drawn},
                                      {"reach", r.reach},
                                      {"mean_us", r.mean_us},
                                      {"median_us", r.median_us},
                                      {"p99_us", r.p99_us}}
                           .dump()
                    << std::endl;
        } else {
          std::cout << std::left << std::setw(16) << problem_name(r.problem) << std::setw(24) << r.solver
                    << std::setw(11) << r.start << std::right << std::setw(9) << r.targets << std::fixed
                    << std::setprecision(4) << std::setw(9) << r.reach << std::setprecision(1) << std::setw(10)
                    << r.mean_us << std::setw(11) << r.median_us << std::setw(10) << r.p99_us << std::endl;
        }
      });
      return 0;
    };
  });
}

}  // namespace lookat::cli
