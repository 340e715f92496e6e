#include <iomanip>
#include <iostream>

#include "cli/commands.h"
#include "spaces/spaces.h"

namespace lookat::cli {

void add_spaces_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("spaces", "Print the state-action spaces: the paper's seven, then the two manipulation-only ones of the\n"
      "fixed-camera baselines (the viewpoint arm stays parked): name, dimension, layout, inverse");
  cmd->callback([&action] {
    action = [] {
      std::cout << std::left << std::setw(6) << "space" << std::setw(5) << "dim" << std::setw(40) << "layout"
                << std::setw(12) << "inverse" << "description\n";
      for (const auto& list : {spaces::all(), spaces::manipulation_only()}) {
        for (const spaces::Space& s : list) {
          std::cout << std::setw(6) << s.name << std::setw(5) << s.dim << std::setw(40) << spaces::layout(s)
                    << std::setw(12) << spaces::inverse_name(s.inverse) << s.description << "\n";
        }
      }
      std::cout << "\np_m: gripper TCP position, p_v: camera position (world, m); eul: extrinsic x-y-z Euler angles;\n"
                   "q: quaternion (w,x,y,z); aa: unit axis + angle in [0, pi]; g: gripper width (m); c: the 17 joints;\n"
                   "c_m: the gripper arm's rail and 7 joints and the gripper.\n";
      return 0;
    };
  });
}

}  // namespace lookat::cli
