// How often a camera sees the task's target in a dataset's demonstrations
// (lookat visibility): each recorded state is posed again in the simulator and
// World::target_visible_fraction read through the chosen camera.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "robot/robot_model.h"
#include "sim/world.h"

namespace lookat::analysis {

/// The camera a replay looks through: one of the scene's views, or the ego
/// camera with the viewpoint arm held where each episode started ("parked":
/// what the camera would have seen had it never moved).
struct ReplayCamera {
  sim::View view = sim::View::ego;
  bool parked = false;
};
/// \brief A sim::view_name() or "parked"; throws std::invalid_argument naming the choices.
ReplayCamera parse_replay_camera(const std::string& name);
std::string replay_camera_name(const ReplayCamera& camera);
/// \brief Every name parse_replay_camera() takes, for help texts.
std::vector<std::string> replay_camera_names();

struct EpisodeVisibility {
  std::uint64_t seed = 0;
  sim::TargetInView target;
  std::vector<double> fractions;  ///< per control step (not in the JSON)
};

struct DatasetVisibility {
  std::string task;
  std::string camera;
  std::vector<EpisodeVisibility> episodes;
  long frames() const;
  /// Frames with the target in view over all frames.
  double visible_fraction() const;
  /// Episodes whose first frame has the target in view over all episodes.
  double first_frame_visible_fraction() const;
  /// {"task", "camera", "frames", "visible_fraction", "first_frame_visible_fraction", "per_episode": [...]}
  std::string to_json() const;
};

/// \brief Replays every demonstration of `dataset`; `progress(done, total)`
/// is called in frames. Throws naming the problem for an unreadable dataset
/// or one whose object state does not fit its task.
DatasetVisibility measure_visibility(const std::filesystem::path& dataset, const ReplayCamera& camera,
                                     const robot::RobotModel& model,
                                     const std::function<void(long, long)>& progress = {});

}  // namespace lookat::analysis
