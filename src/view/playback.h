// lookat view: plays back a dataset's episode or an evaluation's saved
// rollout in the viewer window (pause, step, scrub, speed, cameras, and the
// action chunk the policy was executing), or draws one frame headless.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "robot/robot_model.h"

namespace lookat::view {

struct ViewOptions {
  std::filesystem::path source;          ///< a dataset file, an eval folder or a run directory
  const robot::RobotModel* model = nullptr;  ///< required: the robot the episodes were recorded on
  std::optional<int> demo;               ///< the dataset's episode (default 0)
  std::optional<std::uint64_t> rollout;  ///< or the episode of this seed
  int frame = 0;                         ///< the control step shown first (the screenshot's)
  std::string camera = "free";           ///< the large picture's: free or a sim::view_name()
  std::filesystem::path screenshot;      ///< write the frame here (PNG) instead of opening a window
  int width = 1280, height = 800;
  bool force = false;                    ///< overwrite an existing screenshot
};

/// \brief The dataset to play: `source` itself when it is a file, else the
/// rollouts.h5 of an eval folder, or of the one eval folder of a run
/// directory that has saved rollouts. Throws naming what is missing (and
/// the eval folders to choose from when there are several).
std::filesystem::path find_dataset(const std::filesystem::path& source);

/// \brief Opens the window and plays until it is closed, Esc or stop().
void play(const ViewOptions& options, const std::function<bool()>& stop);

/// \brief Writes the frame `options.frame` as a PNG, headless.
void screenshot(const ViewOptions& options);

}  // namespace lookat::view
