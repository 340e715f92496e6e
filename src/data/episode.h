// One demonstration in memory, as the dataset file stores it: per control step
// t the observation (measured configuration c, task object state, the image
// of one camera, what that camera sees of the task's keypoints) and the action (the commanded configuration). Plain data, no HDF5.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "robot/mjcf.h"
#include "robot/robot_model.h"

namespace lookat::data {

/// The action chunks a policy predicted during a rollout, in its space's
/// coordinates: chunk i was predicted at control step steps[i] and holds
/// `horizon` actions of `dim` numbers, actions[(i * horizon + j) * dim + k].
struct PredictedChunks {
  std::string space;  ///< spaces::Space::name
  int horizon = 0, dim = 0;
  std::vector<long long> steps;
  std::vector<double> actions;

  bool empty() const { return steps.empty(); }
};

struct Episode {
  std::uint64_t seed = 0;
  bool success = false;
  std::string source = "expert";  ///< who made it: "expert" (lookat collect) or "teleop" (a person)
  int image_width = 0;   ///< 0 when no images were recorded
  int image_height = 0;
  std::vector<robot::Config> qpos;           ///< obs/qpos, T x 17
  std::vector<robot::Config> actions;        ///< actions, T x 17
  std::vector<std::vector<double>> object;   ///< obs/object, T x k
  /// The camera the images and obs/visible come from, as sim::view_name()
  /// gives it: "ego" (the viewpoint arm's), "wrist", "static:overview", ...
  std::string camera{robot::mjcf::kEgoCamera};
  std::vector<std::uint8_t> rgb;             ///< obs/<camera>_rgb (image_field), T x H x W x 3
  std::vector<std::vector<double>> visible;  ///< obs/visible, T x 4k, recorded with the images, else empty
  PredictedChunks chunks;                    ///< policy/*, rollouts of lookat eval only

  int length() const { return static_cast<int>(qpos.size()); }
};

}  // namespace lookat::data
