// A teleoperation session: the operator's commands (command.h) move the
// gripper; with the look-at viewpoint the Look-At IK keeps the camera on the
// gripper from a position that follows it at a fixed offset. Saved episodes
// go into the dataset layout of lookat collect, marked as teleoperated.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "data/episode.h"
#include "ik/ik_solver.h"
#include "sim/world.h"
#include "teleop/command.h"

namespace lookat::teleop {

/// Where the camera sits relative to the TCP (world frame) at the start of
/// an episode with the look-at viewpoint: beside and above the gripper, on
/// the viewpoint arm's side, as the expert's vantage points are.
inline const robot::Vec3 kCameraOffset(0.26, 0.0, 0.22);

/// lookat: the Look-At IK keeps the camera on the gripper, from a position
/// that follows it at an offset (the cam_x, cam_y, cam_z axes move the
/// offset); manual: the operator drives the camera's position and its pan and
/// tilt too (EE IK).
enum class Viewpoint { lookat, manual };
/// \brief "lookat" or "manual"; throws std::invalid_argument naming them.
Viewpoint parse_viewpoint(std::string_view name);

/// One episode's driving: integrates the commands into gripper and camera
/// targets and turns them into the commanded configuration.
class Session {
 public:
  /// \brief Resets `world` with seed and starts from its pose. Both are kept by reference.
  Session(sim::World& world, ik::Solver& solver, std::uint64_t seed, Viewpoint viewpoint = Viewpoint::lookat);
  /// \brief One control step with these axis values; returns the configuration commanded.
  robot::Config step(const Command& command);
  double time_s() const;  ///< simulated time since the episode began
  const robot::Vec3& camera_offset() const { return offset_; }  ///< the look-at viewpoint's

 private:
  sim::World& world_;
  ik::Solver& solver_;
  Viewpoint viewpoint_;
  robot::Vec3 p_world_tcp_;
  robot::Mat3 R_world_tcp_;
  robot::Vec3 offset_ = kCameraOffset;
  robot::Vec3 p_world_cam_;  // the manual viewpoint's targets
  robot::Mat3 R_world_cam_;
  double width_ = 0;
  robot::Config command_;
};

struct RecordOptions {
  std::string task;
  const robot::RobotModel* model = nullptr;  ///< required: the robot that is teleoperated
  std::uint64_t seed = 0;          ///< the first episode's; each new episode takes the next
  std::filesystem::path out;       ///< the dataset to write
  int image_width = 96, image_height = 96;
  Viewpoint viewpoint = Viewpoint::lookat;
  bool force = false;
};

/// Where a recording stands, after each control step.
struct RecordProgress {
  int saved = 0, discarded = 0;
  long steps = 0;          ///< control steps of every episode
  int episode_steps = 0;   ///< of the current one
  double t_s = 0;          ///< the current episode's simulated time
  bool success = false;    ///< the task's, now
};

/// \brief The folder a recording keeps its saved episodes in until it ends.
std::filesystem::path parts_folder(const std::filesystem::path& out);

/// \brief Records episodes from an input into `world` (of the options' task
/// and image size): each control step polls the input, then steps the
/// session; save keeps the episode (as a part file at once, so that a crash
/// loses no saved episode), discard and reset drop it, quit, the input's end
/// or after_step returning false (a closed window, Ctrl-C) finish (an unsaved
/// episode is dropped) and merge the saved ones into `out`. Throws naming the
/// problem for an existing `out` without force, saved episodes of an
/// interrupted recording in parts_folder(out), or a recording that saves nothing.
RecordProgress record(sim::World& world, const RecordOptions& options, Input& input,
                      const std::function<bool(const RecordProgress&)>& after_step = {},
                      const std::function<void(const RecordProgress&)>& on_episode = {});

/// \brief record() from an input script, in a world of its own (no window);
/// stop() (Ctrl-C) is polled every step and finishes as quit does.
RecordProgress run_script(const RecordOptions& options, const std::vector<ScriptEvent>& events,
                          const std::function<void(const RecordProgress&)>& on_episode = {},
                          const std::function<bool()>& stop = {});

/// \brief Merges the saved episodes an interrupted recording left in
/// parts_folder(out) into `out` (lookat teleop --recover); returns how many.
int recover(const RecordOptions& options);

}  // namespace lookat::teleop
