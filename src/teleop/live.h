// Teleoperation in a window: the scene with MuJoCo's mouse conventions, the
// keys' help, the episode's state and the ego camera's view as an inset,
// driven by a device (devices.h) or by an input script.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "teleop/command.h"
#include "teleop/session.h"

namespace lookat::teleop {

struct LiveOptions {
  RecordOptions record;
  std::string device = "keyboard";  ///< used when script is empty
  std::vector<ScriptEvent> script;  ///< drives the session instead of a device (tests, reproducible takes)
  std::function<bool()> stop;       ///< polled every step (Ctrl-C): finishes as quit does
};

/// \brief Opens the window and records as record() does; a device's session
/// runs in real time, a script's as fast as it can. Throws std::runtime_error
/// when no window can open or the device is missing (naming the ones there are).
RecordProgress record_in_window(const LiveOptions& options,
                                const std::function<void(const RecordProgress&)>& on_episode = {});

}  // namespace lookat::teleop
