#include <iostream>

#include "cli/commands.h"
#include "base/atomic_file.h"
#include "robot/mjcf.h"

namespace lookat::cli {

void add_mjcf_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "mjcf", "Write the robot scene as MJCF (the model the simulator loads), e.g. to view it in MuJoCo's simulate");
  auto out = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  cmd->add_option("--out", *out, "file to write; '-' for stdout")->required();
  cmd->add_flag("--force", *force, "overwrite an existing file");
  cmd->callback([&action, out, force] {
    action = [out, force] {
      const std::string xml = robot::mjcf::scene_xml(robot::default_model());
      if (*out == "-") {
        std::cout << xml;
      } else {
        base::write_file_atomically(*out, xml, *force);
        std::cerr << "wrote " << *out << "\n";
      }
      return 0;
    };
  });
}

}  // namespace lookat::cli
