// A teleoperation session: the operator's commands (command.h) move the
// gripper; with the look-at viewpoint the Look-At IK keeps the camera on the
// gripper from a position that follows it at a fixed offset. Saved episodes
// go into the dataset layout of lookat collect, marked as teleoperated.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "data/episode.h"
#include "ik/ik_solver.h"
#include "sim/world.h"
#include "teleop/command.h"

namespace lookat::teleop {

/// Where the camera sits relative to the TCP (world frame) with the look-at
/// viewpoint: beside and above the gripper, on the viewpoint arm's side, as
/// the expert's vantage points are.
inline const robot::Vec3 kCameraOffset(0.26, 0.0, 0.22);

/// One episode's driving: integrates the commands into a gripper target and
/// turns it into the commanded configuration.
class Session {
 public:
  /// \brief Resets `world` with seed and starts from its pose. Both are kept by reference.
  Session(sim::World& world, ik::Solver& solver, std::uint64_t seed);
  /// \brief One control step with these axis values; returns the configuration commanded.
  robot::Config step(const Command& command);
  double time_s() const;  ///< simulated time since the episode began

 private:
  sim::World& world_;
  ik::Solver& solver_;
  robot::Vec3 p_world_tcp_;
  robot::Mat3 R_world_tcp_;
  double width_ = 0;
  robot::Config command_;
};

struct ScriptedOptions {
  std::string task;
  std::uint64_t seed = 0;          ///< the first episode's; each new episode takes the next
  std::filesystem::path out;       ///< the dataset to write
  int image_width = 96, image_height = 96;
  bool force = false;
};

struct ScriptedResult {
  int saved = 0, discarded = 0;
  long steps = 0;
};

/// \brief Runs an input script without a window: each event waits for its
/// time in the current episode; save keeps the episode (as a part file at
/// once, so that a crash loses no saved episode), discard and reset drop it,
/// quit or the script's end finish (an unsaved episode is dropped) and merge
/// the saved ones into `out`. Throws naming the problem for an existing `out`
/// without force, or a script that saves nothing.
ScriptedResult run_script(const ScriptedOptions& options, const std::vector<ScriptEvent>& events,
                          const std::function<void(const ScriptedResult&)>& on_episode = {});

}  // namespace lookat::teleop
