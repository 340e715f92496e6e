#include "teleop/devices.h"

#include <SDL2/SDL.h>
#include <spnav.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "base/text.h"

namespace lookat::teleop {
namespace {

std::string joined(const std::vector<std::string>& names) { return names.empty() ? "none" : base::join(names, ", "); }

// Held keys: +1 / -1 pairs per axis.
struct KeyPair {
  Axis axis;
  int plus, minus;
};
constexpr KeyPair kKeyAxes[] = {
    {Axis::x, 'W', 'S'},         {Axis::y, 'A', 'D'},          {Axis::z, 'R', 'F'},
    {Axis::roll, 'E', 'Q'},      {Axis::pitch, sim::key::up, sim::key::down},
    {Axis::yaw, sim::key::left, sim::key::right},              {Axis::gripper, 'X', 'Z'},
    {Axis::cam_x, 'I', 'K'},     {Axis::cam_y, 'J', 'L'},      {Axis::cam_z, 'U', 'O'},
    {Axis::cam_pan, 'N', 'M'},   {Axis::cam_tilt, 'Y', 'H'},
};
constexpr double kFine = 0.3;  // Shift's share of full speed

class Keyboard final : public Input {
 public:
  explicit Keyboard(sim::Viewer& window) : window_(window) {}
  std::optional<Action> poll(double, Command& command) override {
    const double scale = window_.shift_held() ? kFine : 1.0;
    for (const KeyPair& k : kKeyAxes) {
      command[k.axis] = scale * ((window_.key_held(k.plus) ? 1.0 : 0.0) - (window_.key_held(k.minus) ? 1.0 : 0.0));
    }
    for (int key : window_.take_key_presses()) {
      if (key == sim::key::enter) return Action::save;
      if (key == sim::key::backspace) return Action::discard;
      if (key == sim::key::home) return Action::reset;
      if (key == sim::key::escape) return Action::quit;
    }
    return std::nullopt;
  }
  std::string name() const override { return "keyboard"; }

 private:
  sim::Viewer& window_;
};

double stick(Sint16 value) {  // [-1, 1] with a dead zone
  const double v = std::clamp(value / 32767.0, -1.0, 1.0);
  return std::abs(v) < 0.12 ? 0.0 : v;
}

// The SDL2 game-controller mapping (an Xbox-style layout): the left stick moves
// the gripper in x and y, the triggers up and down, the right stick turns it
// (yaw, pitch), the shoulders roll it; A closes, B opens; the d-pad moves the
// camera's offset. Actions stay on the keyboard.
class Gamepad final : public Input {
 public:
  Gamepad() {
    if (SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER) != 0) {
      throw std::runtime_error(std::string("no gamepad: SDL2 cannot start its game-controller support (") +
                               SDL_GetError() + ")");
    }
    for (int i = 0; i < SDL_NumJoysticks() && !pad_; ++i) {
      if (SDL_IsGameController(i)) pad_ = SDL_GameControllerOpen(i);
    }
    if (!pad_) {
      const int joysticks = SDL_NumJoysticks();
      SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
      throw std::runtime_error("no gamepad: SDL2 finds no game controller (" + std::to_string(std::max(0, joysticks)) +
                               " joystick(s) without a controller mapping)");
    }
  }
  ~Gamepad() override {
    SDL_GameControllerClose(pad_);
    SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
  }
  std::optional<Action> poll(double, Command& c) override {
    SDL_GameControllerUpdate();
    const auto axis = [&](SDL_GameControllerAxis a) { return stick(SDL_GameControllerGetAxis(pad_, a)); };
    const auto button = [&](SDL_GameControllerButton b) { return SDL_GameControllerGetButton(pad_, b) ? 1.0 : 0.0; };
    c[Axis::x] = -axis(SDL_CONTROLLER_AXIS_LEFTY);
    c[Axis::y] = -axis(SDL_CONTROLLER_AXIS_LEFTX);
    c[Axis::z] = axis(SDL_CONTROLLER_AXIS_TRIGGERRIGHT) - axis(SDL_CONTROLLER_AXIS_TRIGGERLEFT);
    c[Axis::yaw] = -axis(SDL_CONTROLLER_AXIS_RIGHTX);
    c[Axis::pitch] = -axis(SDL_CONTROLLER_AXIS_RIGHTY);
    c[Axis::roll] = button(SDL_CONTROLLER_BUTTON_RIGHTSHOULDER) - button(SDL_CONTROLLER_BUTTON_LEFTSHOULDER);
    c[Axis::gripper] = button(SDL_CONTROLLER_BUTTON_B) - button(SDL_CONTROLLER_BUTTON_A);
    c[Axis::cam_x] = button(SDL_CONTROLLER_BUTTON_DPAD_UP) - button(SDL_CONTROLLER_BUTTON_DPAD_DOWN);
    c[Axis::cam_y] = button(SDL_CONTROLLER_BUTTON_DPAD_LEFT) - button(SDL_CONTROLLER_BUTTON_DPAD_RIGHT);
    return std::nullopt;
  }
  std::string name() const override { return "gamepad"; }

 private:
  SDL_GameController* pad_ = nullptr;
};

// A SpaceMouse through spacenavd: the puck's push moves the gripper (pushed
// away from you: +x; left: +y; lifted: +z), its twist turns it; the left
// button toggles the gripper between closing and opening.
class SpaceMouse final : public Input {
 public:
  SpaceMouse() {
    if (spnav_open() == -1) {
      throw std::runtime_error("no SpaceMouse: libspnav cannot reach spacenavd (install and start spacenavd, and "
                               "plug the SpaceMouse in)");
    }
  }
  ~SpaceMouse() override { spnav_close(); }
  std::optional<Action> poll(double, Command& c) override {
    spnav_event event;
    while (spnav_poll_event(&event) != 0) {
      if (event.type == SPNAV_EVENT_MOTION) {
        const auto scaled = [](int v) { return std::clamp(v / 350.0, -1.0, 1.0); };
        motion_ = {scaled(-event.motion.z), scaled(-event.motion.x), scaled(event.motion.y),
                   scaled(-event.motion.rz), scaled(event.motion.rx), scaled(event.motion.ry)};
      } else if (event.type == SPNAV_EVENT_BUTTON && event.button.press && event.button.bnum == 0) {
        closing_ = !closing_;
      }
    }
    const Axis axes[] = {Axis::x, Axis::y, Axis::z, Axis::roll, Axis::pitch, Axis::yaw};
    for (int i = 0; i < 6; ++i) c[axes[i]] = motion_[i];
    c[Axis::gripper] = closing_ ? -1.0 : 1.0;
    return std::nullopt;
  }
  std::string name() const override { return "spacemouse"; }

 private:
  std::array<double, 6> motion_{};
  bool closing_ = false;
};

// A device beside the keyboard: both set axes (summed, clamped), the
// keyboard alone raises actions.
class WithKeyboard final : public Input {
 public:
  WithKeyboard(std::unique_ptr<Input> device, sim::Viewer& window) : device_(std::move(device)), keyboard_(window) {}
  std::optional<Action> poll(double t_s, Command& command) override {
    Command from_device;
    device_->poll(t_s, from_device);
    const std::optional<Action> action = keyboard_.poll(t_s, command);
    for (int i = 0; i < kAxes; ++i) command.axes[i] = std::clamp(command.axes[i] + from_device.axes[i], -1.0, 1.0);
    return action;
  }
  std::string name() const override { return device_->name() + " and keyboard"; }

 private:
  std::unique_ptr<Input> device_;
  Keyboard keyboard_;
};

}  // namespace

const std::vector<std::string>& device_names() {
  static const std::vector<std::string> names = {"keyboard", "gamepad", "spacemouse"};
  return names;
}

std::vector<std::string> available_devices(bool window) {
  std::vector<std::string> out;
  if (window) out.push_back("keyboard");
  try {
    Gamepad probe;
    out.push_back("gamepad");
  } catch (const std::runtime_error&) {
  }
  try {
    SpaceMouse probe;
    out.push_back("spacemouse");
  } catch (const std::runtime_error&) {
  }
  return out;
}

std::unique_ptr<Input> open_device(std::string_view name, sim::Viewer& window) {
  if (name == "keyboard") return std::make_unique<Keyboard>(window);
  std::string names;
  for (const auto& n : device_names()) names += (names.empty() ? "" : ", ") + n;
  if (name != "gamepad" && name != "spacemouse") {
    throw std::invalid_argument("unknown device '" + std::string(name) + "'; choose one of " + names);
  }
  try {
    std::unique_ptr<Input> device;
    if (name == "gamepad") {
      device = std::make_unique<Gamepad>();
    } else {
      device = std::make_unique<SpaceMouse>();
    }
    return std::make_unique<WithKeyboard>(std::move(device), window);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string(e.what()) + "; available here: " + joined(available_devices(true)));
  }
}

KeyHelp keyboard_help() {
  const auto label = [](int key) -> std::string {
    switch (key) {
      case sim::key::up: return "Up";
      case sim::key::down: return "Down";
      case sim::key::left: return "Left";
      case sim::key::right: return "Right";
      default: return std::string(1, static_cast<char>(key));
    }
  };
  // One line per group of axes: the gripper's position, its rotation, its
  // opening, the camera's position, its pan and tilt.
  KeyHelp help;
  const int groups[] = {3, 3, 1, 3, 2};
  size_t next = 0;
  for (int size : groups) {
    std::string keys, axes;
    for (int i = 0; i < size; ++i, ++next) {
      const KeyPair& k = kKeyAxes[next];
      keys += (i ? "   " : "") + label(k.plus) + " " + label(k.minus);
      axes += (i ? "  " : "") + std::string(axis_name(k.axis));
    }
    help.keys += keys + "\n";
    help.actions += axes + " + -\n";
  }
  help.keys += "Shift\nEnter  Backspace\nHome  Esc";
  help.actions += "slow\nsave  discard\nreset  quit";
  return help;
}

}  // namespace lookat::teleop

#include "base/text.h"