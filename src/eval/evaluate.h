// Closed-loop evaluation of a trained policy in its task: many environments
// step together so the network runs batched; each keeps its last n_obs_steps
// observations, predicts a chunk, and executes n_action_steps of it through
// its space's inverse (identity, EE IK or Look-At IK, warm-started from the
// current command), until success or the episode limit.
//
// A rollout's world resets from its seed and the policy's starting noise is
// drawn from it too, so the same settings give the same results. The network
// runs batched, and a batch's size and make-up change float32 rounding (seen:
// 1e-7 in an action), which a long failing rollout can amplify: results are
// reproducible for a given --workers, not across --workers counts. Finished
// rollouts survive an interruption (rollouts.csv); --resume runs the rest.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "ik/ik_solver.h"
#include "sim/world.h"
#include "spaces/spaces.h"

namespace lookat::eval {

/// \brief Wilson score interval for k successes in n trials (z = 1.96: 95 %).
std::pair<double, double> wilson_interval(int successes, int trials, double z = 1.96);

/// \brief Executes one action of a space: decodes it to a configuration
/// (warm-started from the world's command) and steps the world. Returns
/// whether the decode converged.
bool execute(const spaces::Space& space, ik::Solver& solver, const Eigen::VectorXd& action, sim::World& world);

struct EvalOptions {
  std::filesystem::path run_dir;
  std::string checkpoint = "latest";
  int episodes = 100;
  std::uint64_t first_seed = 1000000;  ///< far from collection seeds; checked against the run's
  int videos = 0;                      ///< MP4s of the first rollouts (ego and overview)
  int batch = 10;                      ///< environments stepped together
  bool force = false;
  bool resume = false;
};

struct Rollout {
  std::uint64_t seed = 0;
  bool success = false;
  int steps = 0;
  int ik_failures = 0;
};

struct Summary {
  std::string task, space, checkpoint;
  int episodes = 0;
  std::uint64_t first_seed = 0;
  double success_rate = 0;
  std::pair<double, double> success_ci95;
  double duration_mean_steps = 0, duration_std_steps = 0;  ///< successful rollouts only
  double wall_s = 0;
};

/// \brief Runs the evaluation, writing eval/<checkpoint>/{summary.json,
/// rollouts.csv, videos/} in the run directory. on_rollout sees each finished
/// rollout; stop is polled between control steps.
Summary evaluate(const EvalOptions& options, const std::function<void(const Rollout&, int done)>& on_rollout,
                 const std::function<bool()>& stop, bool* interrupted = nullptr);

}  // namespace lookat::eval
