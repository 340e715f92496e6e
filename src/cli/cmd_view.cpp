// `lookat view`: play back a dataset episode or a saved evaluation rollout in
// a window, or write one frame headless.
#include <iostream>

#include "cli/commands.h"
#include "cli/interrupt.h"
#include "cli/progress.h"
#include "sim/world.h"
#include "view/browse.h"
#include "view/playback.h"

namespace lookat::cli {

void add_view_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "view",
      "Play back a dataset's episode, or a rollout that lookat eval --save-rollouts kept, in a window: Space\n"
      "plays and pauses, Left/Right step a frame, PgUp/PgDn a second, Home/End jump, [ ] change the speed,\n"
      "C and V switch the large and the inset camera, N/P the episode; the mouse moves the free camera as in\n"
      "MuJoCo's viewer. A rollout shows the action chunk the policy was executing (spheres at the gripper\n"
      "targets, green first). With --screenshot, writes --frame as a PNG without a window.");
  auto o = std::make_shared<view::ViewOptions>();
  o->model = &robot::default_model();
  auto demo = std::make_shared<int>(0);
  auto rollout = std::make_shared<std::uint64_t>(0);
  cmd->add_option("source", o->source, "a dataset (.h5), an eval folder, or a run directory with one saved evaluation")
      ->required();
  auto* demo_option = cmd->add_option("--demo", *demo, "the dataset's episode to show (from 0)");
  add_seed_option(cmd, "--rollout", *rollout, "show the episode (rollout) of this seed")->excludes(demo_option);
  cmd->add_option("--frame", o->frame, "the control step shown first")->capture_default_str();
  cmd->add_option("--camera", o->camera, "the large picture's camera: free|" + choices(sim::view_names()))
      ->capture_default_str();
  cmd->add_option("--screenshot", o->screenshot, "write the frame to this PNG, headless, and stop");
  cmd->add_option("--width", o->width, "pixels")->capture_default_str();
  cmd->add_option("--height", o->height, "pixels")->capture_default_str();
  cmd->add_flag("--force", o->force, "overwrite an existing screenshot");
  cmd->callback([&action, o, demo, rollout, cmd] {
    action = [=] {
      if (cmd->count("--demo") > 0) o->demo = *demo;
      if (cmd->count("--rollout") > 0) o->rollout = *rollout;
      if (!o->screenshot.empty()) {
        view::screenshot(*o);
        std::cout << "wrote " << o->screenshot.string() << "\n";
        return 0;
      }
      install_interrupt_handler();
      view::play(*o, interrupt_requested);
      return 0;
    };
  });
}

void add_browse_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "browse",
      "A dataset's demonstrations, or the rollouts lookat eval --save-rollouts kept, as a web page that opens\n"
      "from file:// without network: per episode the camera's view beside the overview, and plots of the state\n"
      "and the commanded actions in a space, the gripper, the target-in-view flag and a rollout's predicted\n"
      "chunks, kept in step with the video; a scrubber, play and pause, and the list of episodes. Each episode\n"
      "loads when it is picked. Stop it at any time: run it again to continue.");
  auto o = std::make_shared<view::BrowseOptions>();
  o->model = &robot::default_model();
  cmd->add_option("source", o->source, "a dataset (.h5), an eval folder, or a run directory with one saved evaluation")
      ->required();
  cmd->add_option("--out", o->out, "the page's folder (index.html, episodes/, videos/)")->required();
  cmd->add_option("--space", o->space, "the space the state and actions are plotted in (default: the rollouts' "
                                       "policy's, else L_E)");
  cmd->add_option("--episodes", o->episodes, "the first N episodes (0: all)")->capture_default_str();
  cmd->add_flag("--force", o->force, "write the page again over an existing one");
  cmd->callback([&action, o] {
    action = [=] {
      install_interrupt_handler();
      std::unique_ptr<Progress> bar;
      const auto page = view::browse(
          *o,
          [&](const view::BrowseProgress& p) {
            if (!bar) bar = std::make_unique<Progress>("browse", p.total);
            bar->set_already(p.reused);
            bar->update(p.done);
          },
          interrupt_requested);
      if (page.empty()) {
        std::cerr << "\nstopped; the finished episodes are kept in " << o->out.string() << "; run it again to continue\n";
        return 130;
      }
      if (bar) bar->finish(o->episodes);
      std::cout << "wrote " << page.string() << "\n";
      return 0;
    };
  });
}

}  // namespace lookat::cli
