// Closed-loop rollouts, the loop of lookat eval, for any actor: a trained
// policy (eval/policy_actor.h, a target of its own, the only one of eval that
// links libtorch) or any function from an observation history to actions
// (the Python module's evaluate). Each rollout keeps the actor's last
// n_obs_steps observations (one every frame_stride control steps), asks for
// actions when the last ones have run out, and executes each through its
// space's inverse (identity, EE IK or Look-At IK, warm-started from the
// current command) over frame_stride control steps, until success or the
// episode limit. Rollouts run on worker threads, each with its own world and
// solver; a rollout's world and all its actor's noise come from its seed, so
// the results do not depend on the number of workers.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "data/episode.h"
#include "data/rollout_table.h"
#include "eval/ablation.h"
#include "observation/observation.h"
#include "robot/robot_model.h"
#include "sim/media.h"
#include "sim/world.h"
#include "spaces/spaces.h"

namespace lookat::eval {

/// The episode limit of the paper's release, in control steps: its durations
/// come from episodes of at most this many steps (ours run to the task's
/// limit), so each evaluation also counts the successes within it.
constexpr int kPaperEpisodeLimit = 500;

/// What acts in a rollout: how it observes and what it answers.
struct Actor {
  std::string task;
  const spaces::Space* space = nullptr;  ///< required: its actions' and its state's space
  spaces::RotationFrame rotation_frame = spaces::kDefaultRotationFrame;  ///< the frame of the space's rotations
  observation::ObsMode obs = observation::ObsMode::image;
  sim::View camera = sim::View::ego;  ///< the camera it sees through (image and visible modes)
  int image_width = 96, image_height = 96;
  int n_obs_steps = 2;   ///< observations it is shown
  int frame_stride = 1;  ///< control steps between them, and per action
  /// One rollout's last n_obs_steps observations (oldest first; the first
  /// stands in for frames before the episode) -> the actions to execute next,
  /// in the space. noise_seed: what this answer's randomness comes from.
  std::function<std::vector<Eigen::VectorXd>(const std::vector<observation::Observation>& history,
                                             std::uint64_t noise_seed)>
      act;
  /// Called once on each worker thread before its first rollout.
  std::function<void()> on_worker_start;
};


/// A rollout's outcome, as rollouts.csv holds it.
using Rollout = data::RolloutOutcome;

/// What a rollout may write besides its result.
struct Recording {
  std::unique_ptr<sim::Mp4Writer> video;  ///< every control step: the actor's camera beside the overview
  bool keep_episode = false;              ///< fill `episode` with states, commands and the predicted chunks
  data::Episode episode;
};

/// Saved rollouts whose camera images stand in for a rollout's own
/// (ImageContent::other_rollout): a rollout is shown, at each of its frames,
/// what the camera saw at the same step of its donor (the last recorded step
/// once the donor has ended), posed again from the donor's recorded states.
struct DonorRollouts {
  std::map<std::uint64_t, data::Episode> by_seed;  ///< without images
  /// \brief The donor of a rollout: the next seed here after `seed` (the first
  /// after the last), never the rollout's own; throws when there is no other.
  const data::Episode& donor_of(std::uint64_t seed) const;
};

/// \brief The rollouts an evaluation saved (lookat eval --save-rollouts): its
/// folder or its rollouts.h5. Throws naming the file and how to make it when it
/// is missing, holds another task's rollouts or fewer than two.
DonorRollouts load_donor_rollouts(const std::filesystem::path& path, const std::string& task);

/// \brief Runs a rollout per seed on `workers` threads. `recording(seed)`, when
/// given, says what a rollout records; `finished(rollout, recording)` is
/// called after each, one at a time (under a lock), in the order they end.
/// Stops at the next control step when `stop` returns true (returning false)
/// or when a rollout throws (rethrown here). `ablation` says what the rollouts
/// change from the actor's own loop; donors are required for
/// ImageContent::other_rollout. Image ablations need an actor of image observations.
bool run_rollouts(const Actor& actor, const robot::RobotModel& model, const std::vector<std::uint64_t>& seeds,
                  int workers, const Ablation& ablation, const DonorRollouts* donors,
                  const std::function<Recording(std::uint64_t)>& recording,
                  const std::function<void(const Rollout&, Recording&)>& finished, const std::function<bool()>& stop);

/// What the rollouts of an evaluation come to.
struct Outcome {
  int episodes = 0;
  double success_rate = 0;
  std::pair<double, double> success_ci95;
  double success_rate_paper_limit = 0;  ///< successes within kPaperEpisodeLimit steps, over all rollouts
  int successes = 0;
  /// Successful rollouts only (0 without any): the mean and the sample
  /// standard deviation (n - 1; 0 with one success).
  double duration_mean_steps = 0, duration_std_steps = 0;
  double visible_fraction = std::numeric_limits<double>::quiet_NaN();  ///< mean target_in_view, NaN if none measured
};

/// \brief The noise seed of a rollout's chunk-th request for actions (0, 1, ...):
/// what Actor::act receives, so that a loop written by hand (e.g. in Python)
/// can give a policy the noise that lookat eval gives it.
std::uint64_t rollout_noise_seed(std::uint64_t rollout_seed, int chunk);

/// \brief Success, its interval, durations and target in view of rollouts.
Outcome outcome_of(const std::vector<Rollout>& rollouts);

}  // namespace lookat::eval
