// `lookat teleop`: record demonstrations by driving the robot. This build
// drives it from an input script, without a window (--headless); the live
// window and its devices are not built yet.
#include <fstream>
#include <iostream>

#include "cli/commands.h"
#include "sim/world.h"
#include "teleop/session.h"

namespace lookat::cli {

void add_teleop_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "teleop",
      "Record demonstrations by teleoperation into a dataset (the layout of lookat collect, each demo marked\n"
      "source=teleop). The gripper follows velocity commands (x, y, z along the world axes, roll, pitch, yaw\n"
      "about the TCP's own axes, gripper -1 closes +1 opens); the Look-At IK keeps the camera on the gripper\n"
      "from a position that follows it. This build runs input scripts only: --headless --input-script FILE,\n"
      "JSON lines {\"t\": s, \"axis\": \"x\", \"value\": 0.5} and {\"t\": s, \"action\": \"save\"|\"discard\"|\"reset\"|\"quit\"}\n"
      "with t in simulated seconds since the episode began.");
  auto o = std::make_shared<teleop::ScriptedOptions>();
  auto script = std::make_shared<std::string>();
  auto device = std::make_shared<std::string>();
  auto viewpoint = std::make_shared<std::string>("lookat");
  auto headless = std::make_shared<bool>(false);
  cmd->add_option("--task", o->task, "task: " + choices(sim::task_names()))->required();
  cmd->add_option("--out", o->out, "dataset file to write (.h5)")->required();
  add_seed_option(cmd, "--seed", o->seed, "seed of the first episode (each new episode takes the next)");
  cmd->add_option("--input-script", *script, "drive the session from this script (JSON lines)");
  cmd->add_option("--device", *device, "keyboard|gamepad|spacemouse (not built yet: use --input-script)");
  cmd->add_option("--viewpoint", *viewpoint, "lookat: the camera follows the gripper (manual: not built yet)")
      ->capture_default_str();
  cmd->add_flag("--headless", *headless, "no window (needed with --input-script in this build)");
  cmd->add_flag("--force", o->force, "overwrite an existing dataset");
  cmd->callback([&action, o, script, device, viewpoint, headless] {
    action = [=] {
      if (!device->empty()) {
        throw std::invalid_argument("--device " + *device + " is not available: this build has no live window or "
                                    "input devices yet; its one input is --headless --input-script FILE");
      }
      if (*viewpoint != "lookat") {
        throw std::invalid_argument("--viewpoint " + *viewpoint + " is not available; this build has --viewpoint lookat");
      }
      if (script->empty() || !*headless) {
        throw std::invalid_argument("this build runs teleoperation from an input script without a window: pass "
                                    "--headless --input-script FILE");
      }
      std::ifstream in(*script);
      if (!in) throw std::runtime_error("cannot read the input script " + *script);
      const std::vector<teleop::ScriptEvent> events = teleop::parse_input_script(in, *script);
      const teleop::ScriptedResult r = teleop::run_script(*o, events, [](const teleop::ScriptedResult& so_far) {
        std::cerr << "teleop: " << so_far.saved << " saved, " << so_far.discarded << " discarded\n";
      });
      std::cout << "wrote " << o->out.string() << ": " << r.saved << " teleoperated demonstration(s), " << r.discarded
                << " discarded, " << r.steps << " control steps\n";
      return 0;
    };
  });
}

}  // namespace lookat::cli
