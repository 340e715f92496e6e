// The diffusion policy's public face, free of libtorch headers: training
// (trainer.cpp) and acting (policy.cpp), both on the one model of
// policy/diffusion.h (the benchmark: policy/bench.h).
#pragma once

#include <string>

#include "observation/observation.h"
#include "policy/config.h"
#include "policy/ranks.h"
#include "robot/robot_model.h"

namespace lookat::policy {

/// \brief The threads libtorch's operations use when started from the calling
/// thread (evaluation's workers each use one).
void set_thread_count(int threads);

}  // namespace lookat::policy

#include <filesystem>
#include <functional>
#include <memory>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace lookat::policy {

struct TrainOptions {
  std::filesystem::path data;     ///< dataset from lookat collect
  const spaces::Space* space = nullptr;  ///< required: the state-action space (spaces::by_name)
  PolicyConfig config;            ///< resolved (preset + overrides)
  std::filesystem::path out;      ///< run directory
  bool resume = false;            ///< continue the run in `out` from its latest checkpoint
  bool force = false;             ///< replace an existing run directory
  const robot::RobotModel* model = nullptr;  ///< required: the robot the dataset was recorded on
  /// The frame the space's rotations are given in (run.json's rotation_frame).
  spaces::RotationFrame rotation_frame = spaces::kDefaultRotationFrame;
  Ranks ranks;                    ///< this process's rank of a data-parallel training (one rank: alone)
};

struct EpochReport {
  int epoch = 0;          ///< 1-based, finished
  int epochs = 0;
  double loss = 0;        ///< mean training loss of the epoch
  double lr = 0;
  double samples_per_s = 0;
  long samples = 0;       ///< samples the epoch trained on (its steps x batch_size)
};



struct TrainResult {
  bool interrupted = false;
  bool mid_epoch = false;  ///< interrupted with steps of the next epoch kept (checkpoints/interrupted.pt)
  int epochs_done = 0;
  double final_loss = 0;
};

/// \brief Trains a policy (see docs/policy.md "Training"). on_epoch is called after every
/// epoch; stop is polled between batches: a stop keeps the last checkpoint. on_step, if
/// given, is called after every gradient step with the steps done (a resumed run's
/// included) and the run's total, for progress within an epoch.
TrainResult train(const TrainOptions& options, const std::function<void(const EpochReport&)>& on_epoch,
                  const std::function<bool()>& stop,
                  const std::function<void(long steps_done, long total_steps)>& on_step = {});

using observation::Observation;

/// The format of an exported policy (docs/policy.md "Shipped policies"): a folder of
/// policy.json, config.yaml and weights.pt. Format 2 hashes the weights with
/// the standard FNV-1a-64 (base/fnv1a.h); format 1, still read, with
/// base::kLegacyFnv1aOffsetBasis.
inline constexpr int kExportFormatVersion = 2;

struct ExportResult {
  int epoch = 0;
  long weight_bytes = 0;
};

/// \brief Writes a run's checkpoint ("latest" or an epoch) as an
/// inference-only policy in `out`: EMA weights, normalisers, settings, space,
/// observation, training seeds, dataset fingerprint and commits; no optimiser
/// state, no paths. An existing `out` is replaced only with force, and only
/// once the new policy is complete.
ExportResult export_policy(const std::filesystem::path& run_dir, const std::string& checkpoint,
                           const std::filesystem::path& out, bool force);

/// \brief Whether a folder holds an exported policy (policy.json) rather than a run.
bool is_exported_policy(const std::filesystem::path& dir);

/// \brief A trained policy loaded from a run directory (EMA weights) or an
/// exported policy.
class Policy {
 public:
  /// checkpoint: "latest" or an epoch number (an exported policy holds one:
  /// "latest" or its epoch).
  Policy(const std::filesystem::path& dir, const std::string& checkpoint = "latest");
  ~Policy();
  Policy(Policy&&) noexcept;
  /// \brief For each environment, its last n_obs_steps observations (oldest
  /// first, frame_stride control steps apart) -> the next n_action_steps
  /// actions in the space (unnormalised), one per frame_stride control steps.
  /// With one noise seed per environment, all of that environment's noise
  /// comes from its seed; its chunk can still differ in float32 rounding with
  /// the batch's size and make-up (evaluation therefore asks one at a time).
  std::vector<std::vector<Eigen::VectorXd>> act(const std::vector<std::vector<Observation>>& histories,
                                                const std::vector<std::uint64_t>& noise_seeds = {});
  const PolicyConfig& config() const;
  const spaces::Space& space() const;
  const std::string& task() const;
  /// The camera its images came from (a sim::view_name(); "ego" for runs made before it was recorded).
  const std::string& camera() const;
  int epoch() const;
  const std::vector<std::uint64_t>& train_seeds() const;  ///< seeds of the training demonstrations
  /// The robot it was trained for (data::robot_model_hash), or "" for runs
  /// and exports made before it was recorded.
  const std::string& robot_model_hash() const;
  /// The frame its space's rotations were given in when it was trained
  /// (spaces::kUnrecordedRotationFrame for runs from before the key).
  spaces::RotationFrame rotation_frame() const;
  int state_dim() const;
  int image_width() const;   ///< 0 without images
  int image_height() const;

 private:
  friend ExportResult export_policy(const std::filesystem::path&, const std::string&, const std::filesystem::path&, bool);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lookat::policy
