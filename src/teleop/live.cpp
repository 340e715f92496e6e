#include "teleop/live.h"

#include <chrono>
#include <algorithm>
#include <cstdio>
#include <memory>
#include <thread>

#include "base/number_text.h"
#include "sim/viewer.h"
#include "teleop/devices.h"

namespace lookat::teleop {
namespace {

using base::fixed;

// MuJoCo's viewer's conventions (sim/viewer.h).
constexpr const char* kMouseKeys = "mouse left  right  wheel";
constexpr const char* kMouseActions = "rotate  move  zoom (Shift: level)";

}  // namespace

RecordProgress record_in_window(const LiveOptions& o, const std::function<void(const RecordProgress&)>& on_episode) {
  sim::World world(o.record.task, robot::required(o.record.model, "lookat teleop"),
                   sim::WorldSettings{o.record.image_width, o.record.image_height, false});
  sim::Viewer window(world, sim::Viewer::Mode::window, "lookat teleop: " + o.record.task);
  std::unique_ptr<Input> input;
  if (o.script.empty()) {
    input = open_device(o.device, window);
  } else {
    input = std::make_unique<ScriptInput>(o.script);
  }
  const bool real_time = o.script.empty();
  sim::ViewerFrame frame;
  const KeyHelp keys = keyboard_help();
  frame.help_keys = (o.script.empty() ? keys.keys : std::string("input script")) + "\n" + kMouseKeys;
  frame.help_actions = (o.script.empty() ? keys.actions : std::string("drives the session")) + "\n" + kMouseActions;
  frame.status_names = "task\ninput\nviewpoint\nepisode\nsteps\ntime\nsuccess\nsaved\ndiscarded";
  const std::string viewpoint = o.record.viewpoint == Viewpoint::lookat ? "look-at" : "manual";
  using Clock = std::chrono::steady_clock;
  Clock::time_point start = Clock::now(), last_draw{};
  int episode_steps_before = 0;
  const auto after_step = [&](const RecordProgress& p) {
    if (o.stop && o.stop()) return false;
    if (!window.poll()) return false;
    const Clock::time_point now = Clock::now();
    if (p.episode_steps < episode_steps_before) start = now;  // a new episode
    episode_steps_before = p.episode_steps;
    // At most 25 frames a second: drawing is the slow part on a software
    // rasteriser, and the simulation should keep up with the clock.
    if (now - last_draw >= std::chrono::milliseconds(40)) {
      last_draw = now;
      const double wall_s = std::chrono::duration<double>(now - start).count();
      const std::string pace = real_time && wall_s > 0.5 ? "  (x" + fixed(std::min(1.0, p.t_s / wall_s), 2) + " real time)" : "";
      frame.status_values = o.record.task + "\n" + input->name() + "\n" + viewpoint + "\n" +
                            std::to_string(p.saved + p.discarded + 1) + " (recording)\n" +
                            std::to_string(p.episode_steps) + "\n" + fixed(p.t_s, 2) + " s" +
                            pace + "\n" + (p.success ? "yes" : "no") + "\n" + std::to_string(p.saved) + "\n" +
                            std::to_string(p.discarded);
      window.draw(frame);
    }
    if (real_time) std::this_thread::sleep_until(start + std::chrono::microseconds(static_cast<long>(p.t_s * 1e6)));
    return true;
  };
  return record(world, o.record, *input, after_step, on_episode);
}

}  // namespace lookat::teleop
