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
  std::uint64_t fingerprint = 0;  ///< FNV-1a over every recorded qpos and action
  std::string task;
  int image_height = 0, image_width = 0;
  std::string camera;  ///< the dataset's (data::DatasetInfo::camera)
  std::vector<std::uint64_t> seeds;  ///< of the demonstrations, so evaluation can avoid them
};

/// \brief Reads and encodes a dataset; throws naming the file when it cannot serve the mode.
Corpus load_corpus(const std::filesystem::path& path, const spaces::Space& space, ObsMode mode,
                   const robot::RobotModel& model);

/// \brief The fingerprint as run.json stores it (hex).
std::string fingerprint_text(std::uint64_t fingerprint);

}  // namespace lookat::policy
