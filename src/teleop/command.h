// The device-independent command layer of teleoperation. Every input - a
// keyboard, a gamepad, a SpaceMouse, an input script - is an adapter that sets
// these axes and raises these actions; the session (session.h) alone turns
// them into motion. An axis is a velocity command, a fraction in [-1, 1] of
// its maximum speed below, held until changed.
#pragma once

#include <array>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lookat::teleop {

/// The gripper's twist (translation along the world's x, y, z as in the
/// README's conventions, rotation about the TCP's own x, y, z axes) and its
/// opening (-1 closes, +1 opens).
enum class Axis { x, y, z, roll, pitch, yaw, gripper };
inline constexpr int kAxes = 7;
enum class Action { save, discard, reset, quit };

inline constexpr double kMaxLinearSpeed = 0.15;   ///< m/s of the TCP at an axis value of 1
inline constexpr double kMaxAngularSpeed = 0.8;   ///< rad/s about a TCP axis at 1
inline constexpr double kMaxGripperSpeed = 0.10;  ///< m/s of gripper width at 1

/// What every device's adapter sets: the axes' current values.
struct Command {
  std::array<double, kAxes> axes{};
  double operator[](Axis a) const { return axes[static_cast<int>(a)]; }
  double& operator[](Axis a) { return axes[static_cast<int>(a)]; }
};

/// \brief "x", ..., "gripper"; throws std::invalid_argument naming the axes.
Axis parse_axis(std::string_view name);
/// \brief "save", "discard", "reset", "quit"; throws naming the actions.
Action parse_action(std::string_view name);

/// One line of an input script: at simulated time t (s since the episode
/// began) an axis takes a value, or an action happens.
struct ScriptEvent {
  double t = 0;
  std::optional<Axis> axis;
  double value = 0;
  std::optional<Action> action;
};

/// \brief Reads an input script: JSON lines {"t": s, "axis": name, "value": v}
/// or {"t": s, "action": name}; blank lines are skipped. Throws
/// std::invalid_argument naming `where`, the line and the problem (bad JSON, an
/// unknown axis, a value outside [-1, 1], t going back within an episode).
std::vector<ScriptEvent> parse_input_script(std::istream& in, const std::string& where);

}  // namespace lookat::teleop
