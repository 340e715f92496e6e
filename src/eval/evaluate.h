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
#include "eval/rollouts.h"
#include "eval/ablation.h"
#include "ik/ik_solver.h"
#include "sim/world.h"
#include "spaces/spaces.h"

namespace lookat::eval {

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
  Ablation ablation;                   ///< who moves the camera, what image the policy is shown
  /// The saved rollouts (an evaluation folder or its rollouts.h5) whose
  /// images an ImageContent::other_rollout evaluation shows.
  std::filesystem::path donor;
  /// Also keep every rollout's states and commands as a dataset, rollouts.h5
  /// (the dataset layout, one demo per rollout in seed order, source=policy,
  /// with the action chunks the policy predicted; no images: lookat view,
  /// video and visibility pose the states again).
  bool save_rollouts = false;
  bool force = false;
  bool resume = false;
};

/// An evaluation's outcome (outcome_of its rollouts, once finished), and what it evaluated.
struct Summary : Outcome {
  std::string task, space, checkpoint;
  std::uint64_t first_seed = 0;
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
