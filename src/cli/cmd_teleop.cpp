// `lookat teleop`: record demonstrations by driving the robot, in a window
// with a device, or from an input script (with the window, or --headless).
#include <fstream>
#include <iostream>

#include "cli/commands.h"
#include "cli/interrupt.h"
#include "sim/world.h"
#include "teleop/devices.h"
#include "teleop/live.h"
#include "teleop/session.h"

namespace lookat::cli {

void add_teleop_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "teleop",
      "Record demonstrations by teleoperation into a dataset (the layout of lookat collect, each demo marked\n"
      "source=teleop). The gripper follows velocity commands (x, y, z along the world axes, roll, pitch, yaw\n"
      "about the TCP's own axes, gripper -1 closes +1 opens); with --viewpoint lookat the Look-At IK keeps the\n"
      "camera on the gripper from an offset that follows it (cam_x, cam_y, cam_z move the offset), with manual\n"
      "the operator drives the camera too (cam_x, cam_y, cam_z, cam_pan, cam_tilt). A window shows the scene\n"
      "(MuJoCo's mouse conventions), the keys and the ego view; Enter saves the episode, Backspace discards it,\n"
      "Home resets, Esc quits. An input script (JSON lines {\"t\": s, \"axis\": \"x\", \"value\": 0.5} and\n"
      "{\"t\": s, \"action\": \"save\"|\"discard\"|\"reset\"|\"quit\"}, t in simulated seconds since the episode began)\n"
      "drives the same commands, in the window or --headless.");
  auto o = std::make_shared<teleop::LiveOptions>();
  o->record.model = &robot::default_model();
  auto script = std::make_shared<std::string>();
  auto viewpoint = std::make_shared<std::string>("lookat");
  auto headless = std::make_shared<bool>(false);
  auto recover = std::make_shared<bool>(false);
  cmd->add_option("--task", o->record.task, "task: " + choices(sim::task_names()))->required();
  cmd->add_option("--out", o->record.out, "dataset file to write (.h5)")->required();
  add_seed_option(cmd, "--seed", o->record.seed, "seed of the first episode (each new episode takes the next)");
  cmd->add_option("--device", o->device, "input device: " + choices(teleop::device_names()))->capture_default_str();
  cmd->add_option("--input-script", *script, "drive the session from this script (JSON lines) instead of a device");
  cmd->add_option("--viewpoint", *viewpoint, "lookat|manual: who aims the camera")->capture_default_str();
  cmd->add_flag("--headless", *headless, "no window (with --input-script)");
  cmd->add_flag("--recover", *recover, "merge the saved episodes of an interrupted recording into --out, and stop");
  cmd->add_flag("--force", o->record.force, "overwrite an existing dataset");
  cmd->callback([&action, o, script, viewpoint, headless, recover, cmd] {
    action = [=] {
      o->record.viewpoint = teleop::parse_viewpoint(*viewpoint);
      if (*recover) {
        const int n = teleop::recover(o->record);
        std::cout << "wrote " << o->record.out.string() << ": " << n << " recovered teleoperated demonstration(s)\n";
        return 0;
      }
      if (!script->empty()) {
        if (cmd->count("--device") > 0) throw std::invalid_argument("give --device or --input-script, not both");
        std::ifstream in(*script);
        if (!in) throw std::runtime_error("cannot read the input script " + *script);
        o->script = teleop::parse_input_script(in, *script);
      } else if (*headless) {
        throw std::invalid_argument("--headless needs --input-script FILE: a device is read through the window");
      }
      install_interrupt_handler();
      o->stop = interrupt_requested;
      const auto on_episode = [](const teleop::RecordProgress& so_far) {
        std::cerr << "teleop: " << so_far.saved << " saved, " << so_far.discarded << " discarded\n";
      };
      const teleop::RecordProgress r = *headless ? teleop::run_script(o->record, o->script, on_episode, interrupt_requested)
                                                 : teleop::record_in_window(*o, on_episode);
      std::cout << "wrote " << o->record.out.string() << ": " << r.saved << " teleoperated demonstration(s), "
                << r.discarded << " discarded, " << r.steps << " control steps\n";
      return 0;
    };
  });
}

}  // namespace lookat::cli
