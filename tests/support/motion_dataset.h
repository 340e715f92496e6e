// A small dataset without images for training tests: the home pose with
// smooth motion, three episodes of 30 steps.
#pragma once

#include <cmath>
#include <filesystem>
#include <vector>

#include "robot/robot_model.h"
#include "support/dataset_file.h"

namespace lookat::testing {

inline std::filesystem::path write_motion_dataset(const std::filesystem::path& dir) {
  std::vector<data::Episode> episodes(3);
  for (int e = 0; e < 3; ++e) {
    episodes[e].seed = e;
    episodes[e].success = true;
    for (int t = 0; t < 30; ++t) {
      robot::Config q = robot::default_model().home;
      q[2] += 0.2 * std::sin(0.1 * t + e);
      q[11] += 0.1 * std::cos(0.1 * t);
      episodes[e].qpos.push_back(q);
      q[2] += 0.01;
      episodes[e].actions.push_back(q);
      episodes[e].object.push_back({0.1 * e, 0.0, 0.025});
    }
  }
  return write_dataset(dir, "tiny", episodes, {"a", "b", "c"});
}

}  // namespace lookat::testing
