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
/// docs/guide.md's conventions, rotation about the TCP's own x, y, z axes) and its
/// opening (-1 closes, +1 opens); then the camera: cam_x, cam_y, cam_z move
/// it along the world axes (with the look-at viewpoint: its offset from the
/// gripper), cam_pan turns it about the world's z and cam_tilt about its own
/// image-right axis (the manual viewpoint only).
enum class Axis { x, y, z, roll, pitch, yaw, gripper, cam_x, cam_y, cam_z, cam_pan, cam_tilt };
inline constexpr int kAxes = 12;
enum class Action { save, discard, reset, quit };

inline constexpr double kMaxLinearSpeed = 0.15;   ///< m/s of the TCP, or the camera, at an axis value of 1
inline constexpr double kMaxAngularSpeed = 0.8;   ///< rad/s about a TCP or camera axis at 1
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

/// \brief "x", ..., "cam_tilt".
std::string_view axis_name(Axis axis);

/// Where commands come from: a device's adapter or an input script. Polled
/// once per control step; the session does the rest.
class Input {
 public:
  virtual ~Input() = default;
  /// \brief Sets `command` for the control step at t_s (simulated seconds
  /// since the episode began) and returns an action if one was raised.
  virtual std::optional<Action> poll(double t_s, Command& command) = 0;
  /// \brief True once the input has nothing more to give (a script's end).
  virtual bool finished() const { return false; }
  virtual std::string name() const = 0;  ///< "keyboard", "input script", ...
};

/// \brief Reads an input script: JSON lines {"t": s, "axis": name, "value": v}
/// or {"t": s, "action": name}; blank lines are skipped. Throws
/// std::invalid_argument naming `where`, the line and the problem (bad JSON, an
/// unknown axis, a value outside [-1, 1], t going back within an episode).
std::vector<ScriptEvent> parse_input_script(std::istream& in, const std::string& where);

}  // namespace lookat::teleop

namespace lookat::teleop {

/// An input script as an Input: each event takes effect at its time in the
/// current episode; an action ends the episode, and the events after it wait
/// for the next one.
class ScriptInput final : public Input {
 public:
  explicit ScriptInput(std::vector<ScriptEvent> events) : events_(std::move(events)) {}
  std::optional<Action> poll(double t_s, Command& command) override;
  bool finished() const override { return next_ == events_.size(); }
  std::string name() const override { return "input script"; }

 private:
  std::vector<ScriptEvent> events_;
  size_t next_ = 0;
};

}  // namespace lookat::teleop
