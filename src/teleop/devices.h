// Input devices as adapters onto the command layer (command.h). The keyboard
// is read from the teleoperation window; a gamepad through SDL2's
// game-controller API; a SpaceMouse through libspnav (spacenavd). With a
// gamepad or a SpaceMouse the keyboard still works beside it (its axes add
// up, clamped to [-1, 1]), so the window's keys save, discard and quit.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sim/viewer.h"
#include "teleop/command.h"

namespace lookat::teleop {

/// \brief keyboard, gamepad, spacemouse.
const std::vector<std::string>& device_names();

/// \brief The devices usable now (the keyboard with a window; a gamepad or a
/// SpaceMouse when one answers), for error messages.
std::vector<std::string> available_devices(bool window);

/// \brief Opens a device; the keyboard reads `window`'s keys. Throws
/// std::runtime_error naming a missing device (no game controller, no
/// spacenavd) and the devices that are available, std::invalid_argument for
/// an unknown name.
std::unique_ptr<Input> open_device(std::string_view name, sim::Viewer& window);

/// The keyboard's keys, for the window's help: two columns, line for line.
struct KeyHelp {
  std::string keys, actions;
};
KeyHelp keyboard_help();

}  // namespace lookat::teleop
