// A dataset file made from episodes built in a test: each is written as a
// part, then the parts are merged, as lookat collect does.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "data/dataset.h"

namespace lookat::testing {

inline std::filesystem::path write_dataset(const std::filesystem::path& dir, const std::string& name,
                                           const std::vector<data::Episode>& episodes,
                                           const std::vector<std::string>& object_labels,
                                           const std::string& task = "pick_place",
                                           const std::vector<std::string>& visible_labels = {}) {
  std::vector<std::filesystem::path> parts;
  for (size_t e = 0; e < episodes.size(); ++e) {
    parts.push_back(dir / (name + "_part" + std::to_string(e) + ".h5"));
    data::write_episode_file(parts.back(), episodes[e]);
  }
  data::DatasetInfo info;
  info.task = task;
  info.control_hz = 50;
  info.object_labels = object_labels;
  info.visible_labels = visible_labels;
  info.env_args = "{}";
  info.version = "test";
  const std::filesystem::path path = dir / (name + ".h5");
  data::merge_episode_files(path, parts, info);
  return path;
}

}  // namespace lookat::testing
