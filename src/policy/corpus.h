// A dataset in memory as training reads it: every recorded step's observation
// (through the observation contract) and action encoded in the run's space,
// images kept as uint8. Internal to policy.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "policy/config.h"
#include "robot/robot_model.h"
#include "spaces/spaces.h"

namespace lookat::policy {

struct Corpus {
  Eigen::MatrixXd states;   ///< (N, state_dim): the observation's state vector
  Eigen::MatrixXd actions;  ///< (N, action_dim)
  torch::Tensor images;     ///< (N, H, W, 3) uint8, or undefined without images
  std::vector<std::pair<long, long>> episodes;  ///< [begin, end) rows
  /// The dataset's content, whatever the mode reads of it: FNV-1a-64
  /// (base/fnv1a.h) over each demonstration's seed, qpos, actions, object
  /// state, visible keypoints and images, in demonstration order.
  std::uint64_t fingerprint = 0;
  std::string robot_model_hash;  ///< the robot it was recorded with, or "" when the dataset predates it
  std::string task;
  int image_height = 0, image_width = 0;
  std::string camera;  ///< the dataset's (data::DatasetInfo::camera)
  std::vector<std::uint64_t> seeds;  ///< of the demonstrations, so evaluation can avoid them
};

/// \brief Reads and encodes a dataset; throws naming the file when it cannot serve the mode.
Corpus load_corpus(const std::filesystem::path& path, const spaces::Space& space, ObsMode mode,
                   const robot::RobotModel& model, spaces::RotationFrame frame = spaces::kDefaultRotationFrame);

/// What run.json's "fingerprint_version" says of its dataset_fingerprint:
/// 2 is Corpus::fingerprint; runs without the key carry the first one (qpos
/// and actions only, base::kLegacyFnv1aOffsetBasis).
inline constexpr int kFingerprintVersion = 2;

}  // namespace lookat::policy
