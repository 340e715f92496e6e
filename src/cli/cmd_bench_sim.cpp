// `lookat bench sim`: physics rate, render time and full control steps
// (10 physics substeps + Look-At IK, the ego camera rendered every step or at
// the policy's clock), on one thread.
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "expert/expert.h"
#include "policy/config.h"
#include "sim/world.h"

namespace lookat::cli {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

void add_bench_sim_command(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand("sim",
                                   "Simulation speed on one thread: physics steps/s, ms per 96x96 ego render, and\n"
                                   "control steps/s with IK and rendering (the expert doing the task): rendering\n"
                                   "every step (as collection records) and at the policy's clock (as evaluation).");
  auto json_out = std::make_shared<bool>(false);
  auto task = std::make_shared<std::string>("pick_place");
  cmd->add_flag("--json", *json_out, "print JSON");
  cmd->add_option("--task", *task, "task")->capture_default_str();
  auto frame_stride = std::make_shared<int>(policy::load_config("cpu").frame_stride);
  cmd->add_option("--frame-stride", *frame_stride,
                  "control steps per policy step, for the policy-clock rate (default: the cpu preset's)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->callback([&action, json_out, task, frame_stride] {
    action = [json_out, task, frame_stride] {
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
      // Full control steps: the expert's Look-At IK and 10 substeps each, and
      // the ego camera rendered every `stride` steps: every step as collection
      // records it (stride 1), or at the policy's clock as evaluation renders
      // it, its image and the target's visible share every frame_stride steps.
      expert::Expert expert(world.model());
      const auto control_steps_per_s = [&](int stride, bool visible_share) {
        long steps = 0;
        double elapsed = 0;
        for (std::uint64_t seed = 0; steps < 3000; ++seed) {
          world.reset(seed);
          expert.begin(world, seed);
          const auto t = Clock::now();
          while (world.step_count() < world.episode_limit() && !expert.finished(world) && !world.success()) {
            if (world.step_count() % stride == 0) {
              world.render(sim::View::ego, 96, 96);
              if (visible_share) (void)world.target_visible_fraction(sim::View::ego);
            }
            world.step(expert.act(world));
            ++steps;
          }
          elapsed += seconds_since(t);
        }
        return steps / elapsed;
      };
      const double every_step = control_steps_per_s(1, false);
      const double at_policy_clock = control_steps_per_s(*frame_stride, true);
      const nlohmann::json result = {{"task", *task},
                                     {"threads", 1},
                                     {"gl", std::string(world.gl_backend())},
                                     {"image", "96x96"},
                                     {"physics_steps_per_s", std::round(physics_per_s)},
                                     {"render_ms", std::round(render_ms * 1000) / 1000},
                                     {"visible_ms", std::round(visible_ms * 1000) / 1000},
                                     {"control_steps_per_s", std::round(every_step)},
                                     {"frame_stride", *frame_stride},
                                     {"control_steps_per_s_policy_clock", std::round(at_policy_clock)}};
      if (*json_out) {
        std::cout << result.dump() << std::endl;
      } else {
        std::cout << "physics steps/s      " << result["physics_steps_per_s"] << "\nrender ms (96x96)    "
                  << result["render_ms"] << " (" << result["gl"].get<std::string>() << ")\nvisible ms           "
                  << result["visible_ms"] << " (segmentation 96x96 + keypoints)\ncontrol steps/s      "
                  << result["control_steps_per_s"] << " (10 substeps + Look-At IK + ego render, 1 thread)\n"
                  << "  at the policy's clock " << result["control_steps_per_s_policy_clock"]
                  << " (ego render + target's visible share every " << *frame_stride << " steps, as lookat eval)\n";
      }
      return 0;
    };
  });
}

}  // namespace lookat::cli
