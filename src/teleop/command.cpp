#include "teleop/command.h"

#include <nlohmann/json.hpp>

#include "base/text.h"

#include <cmath>
#include <stdexcept>

namespace lookat::teleop {
namespace {

constexpr std::array<std::string_view, kAxes> kAxisNames = {"x",     "y",     "z",     "roll",    "pitch",   "yaw",
                                                            "gripper", "cam_x", "cam_y", "cam_z", "cam_pan", "cam_tilt"};
constexpr std::array<std::string_view, 4> kActionNames = {"save", "discard", "reset", "quit"};

}  // namespace

std::string_view axis_name(Axis axis) { return kAxisNames[static_cast<int>(axis)]; }


std::optional<Action> ScriptInput::poll(double t_s, Command& command) {
  while (next_ < events_.size() && events_[next_].t <= t_s + 1e-9) {
    const ScriptEvent& e = events_[next_++];
    if (!e.axis) return e.action;
    command[*e.axis] = e.value;
  }
  return std::nullopt;
}

Axis parse_axis(std::string_view name) {
  for (int i = 0; i < kAxes; ++i) {
    if (kAxisNames[i] == name) return static_cast<Axis>(i);
  }
  throw std::invalid_argument("unknown axis '" + std::string(name) + "'; axes are " + base::join(kAxisNames, ", "));
}

Action parse_action(std::string_view name) {
  for (size_t i = 0; i < kActionNames.size(); ++i) {
    if (kActionNames[i] == name) return static_cast<Action>(i);
  }
  throw std::invalid_argument("unknown action '" + std::string(name) + "'; actions are " + base::join(kActionNames, ", "));
}

std::vector<ScriptEvent> parse_input_script(std::istream& in, const std::string& where) {
  std::vector<ScriptEvent> events;
  double episode_t = 0;  // times restart with each episode, and never go back within one
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string at = where + ":" + std::to_string(number) + ": ";
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object()) throw std::invalid_argument(at + "not a JSON object: " + line);
    if (!j.contains("t") || !j["t"].is_number()) throw std::invalid_argument(at + "needs \"t\", seconds since the episode began");
    ScriptEvent e;
    e.t = j["t"].get<double>();
    if (!std::isfinite(e.t) || e.t < 0) throw std::invalid_argument(at + "t must be a time of at least 0 s");
    if (e.t < episode_t) {
      throw std::invalid_argument(at + "t goes back (from " + std::to_string(episode_t) + " s) within an episode");
    }
    try {
      if (j.contains("axis") == j.contains("action")) {
        throw std::invalid_argument("give either \"axis\" with \"value\" or \"action\"");
      }
      if (j.contains("action")) {
        if (!j["action"].is_string()) throw std::invalid_argument("\"action\" must be a name");
        e.action = parse_action(j["action"].get<std::string>());
      } else {
        if (!j["axis"].is_string()) throw std::invalid_argument("\"axis\" must be a name");
        e.axis = parse_axis(j["axis"].get<std::string>());
        if (!j.contains("value") || !j["value"].is_number()) throw std::invalid_argument("an axis needs a numeric \"value\"");
        e.value = j["value"].get<double>();
        if (!(e.value >= -1 && e.value <= 1)) throw std::invalid_argument("value must be in [-1, 1]");
      }
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument(at + error.what());
    }
    episode_t = e.action && *e.action != Action::quit ? 0.0 : e.t;
    events.push_back(e);
  }
  return events;
}

}  // namespace lookat::teleop

#include "base/text.h"