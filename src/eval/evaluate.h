// Closed-loop evaluation of a trained policy in its task: worker threads run
// rollouts in parallel; each rollout keeps its last n_obs_steps observations
// (one every frame_stride control steps), predicts a chunk, and executes
// n_action_steps of it through its space's inverse (identity, EE IK or
// Look-At IK, warm-started from the current command), each action over
// frame_stride control steps, until success or the episode limit.
//
// A rollout's world resets from its seed and all the policy's noise is drawn
// from it too, and the network sees one rollout at a time (a batch's size and
// make-up would change float32 rounding), so the same settings give the same
// results for any --workers. Finished rollouts survive an interruption
// (rollouts.csv); --resume runs the rest.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "env/action.h"
#include "eval/viewpoint.h"
#include "ik/ik_solver.h"
#include "sim/world.h"
#include "spaces/spaces.h"

namespace lookat::eval {

/// The episode limit of the paper's release, in control steps: its durations
/// come from episodes of at most this many steps (ours run to the task's
/// limit), so each evaluation also counts the successes within it.
constexpr int kPaperEpisodeLimit = 500;

/// \brief Wilson score interval for k successes in n trials (z = 1.96: 95 %).
std::pair<double, double> wilson_interval(int successes, int trials, double z = 1.96);

// How a policy action is carried out (env/action.h), as evaluation uses it.
using env::execute;
using env::Move;
using env::plan_move;

struct EvalOptions {
  std::filesystem::path run_dir;       ///< a run directory or an exported policy
  /// Required: the robot the rollouts run on; a policy trained for another
  /// (run.json's robot_model_hash) is refused.
  const robot::RobotModel* model = nullptr;
  std::filesystem::path out;           ///< where results go; empty: eval/<folder>/ in run_dir
  std::string checkpoint = "latest";
  int episodes = 100;
  std::uint64_t first_seed = 1000000;  ///< far from collection seeds; checked against the run's
  int videos = 0;                      ///< MP4s of the first rollouts (ego and overview)
  int workers = 2;                     ///< rollouts in parallel (threads)
  Viewpoint viewpoint;                 ///< follow, or hold after some seconds
  /// Also keep every rollout's states and commands as a dataset, rollouts.h5
  /// (the dataset layout, one demo per rollout in seed order, source=policy,
  /// with the action chunks the policy predicted; no images: lookat view,
  /// video and visibility pose the states again).
  bool save_rollouts = false;
  bool force = false;
  bool resume = false;
};

struct Rollout {
  std::uint64_t seed = 0;
  bool success = false;
  int steps = 0;
  int ik_failures = 0;
  /// Policy frames at which the policy's camera had the task's target in view
  /// (sim::kTargetInViewFraction), over all its policy frames; NaN in rows
  /// written before it was measured.
  double target_in_view = std::numeric_limits<double>::quiet_NaN();
};

struct Summary {
  std::string task, space, checkpoint;
  int episodes = 0;
  std::uint64_t first_seed = 0;
  double success_rate = 0;
  std::pair<double, double> success_ci95;
  double success_rate_paper_limit = 0;  ///< successes within kPaperEpisodeLimit steps, over all rollouts
  double duration_mean_steps = 0, duration_std_steps = 0;  ///< successful rollouts only
  double visible_fraction = 0;  ///< Rollout::target_in_view's mean (over rollouts that have it)
  double wall_s = 0;
};

/// What an evaluation has done when a rollout finishes; done and successes
/// include the rollouts a resumed evaluation found finished (resumed of them).
struct EvalProgress {
  Rollout last;
  int done = 0, successes = 0, resumed = 0;
};

/// \brief Runs the evaluation, writing summary.json, rollouts.csv and videos/
/// into options.out, or else eval/<eval_folder_name>/ in the run directory. on_rollout is called after
/// each finished rollout; stop is polled between control steps.
Summary evaluate(const EvalOptions& options, const std::function<void(const EvalProgress&)>& on_rollout,
                 const std::function<bool()>& stop, bool* interrupted = nullptr);

}  // namespace lookat::eval
