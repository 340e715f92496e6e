// lookat browse: a dataset's demonstrations or an evaluation's saved rollouts
// as a web page. Per episode the camera's view beside the overview as one
// video, and time-synchronised plots of the state and the actions in a chosen
// space, the gripper, the target-in-view flag and, for rollouts, the action
// chunks the policy predicted; a scrubber, play and pause, and the list of
// episodes. Each episode's data is its own script (episodes/ep_N.js), loaded
// when it is picked, so a large dataset opens at once; the page works from
// file:// with no network (data through script tags, not fetch).
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "robot/robot_model.h"

namespace lookat::view {

struct BrowseOptions {
  std::filesystem::path source;  ///< a dataset file, an eval folder or a run directory (find_dataset)
  std::filesystem::path out;     ///< the page's folder
  const robot::RobotModel* model = nullptr;  ///< required: the robot the episodes were recorded on
  /// The space the state and actions are plotted in; empty: the rollouts'
  /// policy's space, else L_E.
  std::string space;
  int episodes = 0;  ///< the first N episodes; 0: all
  bool force = false;
};

struct BrowseProgress {
  int done = 0, total = 0, reused = 0;
};

/// \brief Writes the page (out/index.html, out/episodes/, out/videos/); an
/// episode whose files are there already is kept, so an interrupted run
/// continues. Refuses an existing page without force. Returns index.html,
/// or an empty path when stopped.
std::filesystem::path browse(const BrowseOptions& options, const std::function<void(const BrowseProgress&)>& on_episode,
                             const std::function<bool()>& stop);

}  // namespace lookat::view
