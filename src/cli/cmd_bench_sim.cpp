// `lookat bench sim`: physics rate, render time and full control steps
// (10 physics substeps + Look-At IK + one ego render), on one thread.
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "expert/expert.h"
#include "sim/world.h"

namespace lookat::cli {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

void add_bench_sim_command(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand("sim",
                                   "Simulation speed on one thread: physics steps/s, ms per 96x96 ego render, and\n"
                                   "control steps/s with IK and rendering (the expert doing the task).");
  auto json_out = std::make_shared<bool>(false);
  auto task = std::make_shared<std::string>("pick_place");
  cmd->add_flag("--json", *json_out, "print JSON");
  cmd->add_option("--task", *task, "task")->capture_default_str();
  cmd->callback([&action, json_out, task] {
    action = [json_out, task] {
      sim::World world(*task, robot::default_model());
      // Physics: hold the pose.
      const robot::Config hold = world.command();
      constexpr int kHoldSteps = 2000;
      auto t0 = Clock::now();
      for (int i = 0; i < kHoldSteps; ++i) world.step(hold);
      const double physics_per_s = kHoldSteps * sim::kSubsteps / seconds_since(t0);
      // Rendering at 96x96, after a warm-up frame (creates the GL context).
      world.render(sim::View::ego, 96, 96);
      constexpr int kFrames = 300;
      t0 = Clock::now();
      for (int i = 0; i < kFrames; ++i) world.render(sim::View::ego, 96, 96);
      const double render_ms = 1e3 * seconds_since(t0) / kFrames;
      // The visible observation: a segmentation pass and the keypoints'
      // features. The world caches its segmentation per state, so each frame
      // follows a control step, whose time (measured above) is taken off.
      t0 = Clock::now();
      for (int i = 0; i < kFrames; ++i) {
        world.step(hold);
        world.visible_state();
      }
      const double step_ms = 1e3 * sim::kSubsteps / physics_per_s;
      const double visible_ms = 1e3 * seconds_since(t0) / kFrames - step_ms;
      // Full control steps: the expert's Look-At IK, 10 substeps, one ego render.
      expert::Expert expert(world.model());
      long steps = 0;
      double elapsed = 0;
      for (std::uint64_t seed = 0; steps < 3000; ++seed) {
        world.reset(seed);
        expert.begin(world, seed);
        t0 = Clock::now();
        while (world.step_count() < world.episode_limit() && !expert.finished(world) && !world.success()) {
          world.render(sim::View::ego, 96, 96);
          world.step(expert.act(world));
          ++steps;
        }
        elapsed += seconds_since(t0);
      }
      const nlohmann::json result = {{"task", *task},
                                     {"threads", 1},
                                     {"gl", std::string(world.gl_backend())},
                                     {"image", "96x96"},
                                     {"physics_steps_per_s", std::round(physics_per_s)},
                                     {"render_ms", std::round(render_ms * 1000) / 1000},
                                     {"visible_ms", std::round(visible_ms * 1000) / 1000},
                                     {"control_steps_per_s", std::round(steps / elapsed)}};
      if (*json_out) {
        std::cout << result.dump() << std::endl;
      } else {
        std::cout << "physics steps/s      " << result["physics_steps_per_s"] << "\nrender ms (96x96)    "
                  << result["render_ms"] << " (" << result["gl"].get<std::string>() << ")\nvisible ms           "
                  << result["visible_ms"] << " (segmentation 96x96 + keypoints)\ncontrol steps/s      "
                  << result["control_steps_per_s"] << " (10 substeps + Look-At IK + ego render, 1 thread)\n";
      }
      return 0;
    };
  });
}

}  // namespace lookat::cli
