// `lookat eval`: closed-loop rollouts of a trained policy.
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "cli/interrupt.h"
#include "cli/progress.h"
#include "eval/evaluate.h"
#include "sim/world.h"

namespace lookat::cli {

void add_eval_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "eval",
      "Evaluate a trained policy in closed loop on held-out seeds. Writes eval/<checkpoint>/summary.json\n"
      "(success rate with a 95 % Wilson interval, duration of the successful rollouts), rollouts.csv\n"
      "and --video K MP4s (ego and overview) in the run directory, or in --out.");
  auto o = std::make_shared<eval::EvalOptions>();
  o->model = &robot::default_model();
  auto run = std::make_shared<std::string>();
  cmd->add_option("run", *run, "run directory from lookat train, or a policy from lookat export")->required();
  cmd->add_option("--out", o->out, "write the results here instead of into the run's eval/ folder");
  cmd->add_option("--episodes", o->episodes, "rollouts")->capture_default_str();
  add_seed_option(cmd, "--seed", o->first_seed, "seed of the first rollout (never one used for training)");
  cmd->add_option("--checkpoint", o->checkpoint, "latest or an epoch number")->capture_default_str();
  cmd->add_option("--video", o->videos, "MP4s of the first K rollouts")->capture_default_str();
  cmd->add_option("--workers", o->workers, "rollouts run in parallel (threads; the results do not depend on it)")
      ->capture_default_str();
  auto viewpoint = std::make_shared<std::string>("follow");
  cmd->add_option("--viewpoint", *viewpoint,
                  "follow (the policy moves the camera); hold-after:T: the viewpoint arm follows the policy\n"
                  "for T seconds, then holds its pose (hold-after:0: it never leaves the parked start); or\n"
                  "expert: the expert's viewpoint rule drives it from the live scene (docs/study.md), the policy\n"
                  "keeps the gripper; results go to eval/<checkpoint>-hold-after-Ts/ or -expert-viewpoint/")
      ->capture_default_str();
  auto image = std::make_shared<std::string>("seen");
  cmd->add_option("--image", *image,
                  "what image the policy is shown: seen (its camera's), black, or other-rollout: what the\n"
                  "camera saw at the same step of another rollout (--donor); the camera still moves as\n"
                  "commanded; results go to eval/<checkpoint>-black-image/ or -other-image/")
      ->capture_default_str();
  cmd->add_option("--donor", o->donor,
                  "for --image other-rollout: an evaluation folder written with --save-rollouts (or its\n"
                  "rollouts.h5); each rollout is shown the next seed's rollout there");
  cmd->add_flag("--force", o->force, "evaluate again over an existing result");
  cmd->add_flag("--resume", o->resume, "continue an interrupted evaluation");
  cmd->add_flag("--save-rollouts", o->save_rollouts,
                "also write rollouts.h5: each rollout's states and commands in the dataset layout (source=policy), "
                "for lookat video and lookat visibility");
  cmd->callback([&action, o, run, viewpoint, image] {
    action = [=] {
      o->ablation = {eval::parse_viewpoint(*viewpoint), eval::parse_image_content(*image)};
      if (o->videos < 0) throw std::invalid_argument("--video must not be negative");
      if (o->episodes < 1) throw std::invalid_argument("--episodes must be at least 1");
      if (o->first_seed + static_cast<std::uint64_t>(o->episodes) - 1 > sim::kMaxSeed) {
        throw std::invalid_argument("--seed + --episodes - 1 must be at most " + std::to_string(sim::kMaxSeed));
      }
      o->run_dir = *run;
      install_interrupt_handler();
      Progress bar("eval", o->episodes);
      bool interrupted = false;
      const eval::Summary s = eval::evaluate(
          *o,
          [&](const eval::EvalProgress& p) {
            bar.set_already(p.resumed);  // found finished: not this run's rate
            std::ostringstream note;
            note << "success " << std::fixed << std::setprecision(2) << static_cast<double>(p.successes) / p.done;
            bar.update(p.done, note.str());
          },
          interrupt_requested, &interrupted);
      if (interrupted) {
        std::cerr << "\nstopped; finished rollouts are kept in " << (o->out.empty() ? *run + "/eval/" : o->out.string())
                  << "; rerun with --resume to continue\n";
        return 130;
      }
      std::ostringstream note;
      note << "success " << std::fixed << std::setprecision(2) << s.success_rate;
      bar.finish(s.episodes, note.str());
      std::cout << s.task << " " << s.space << " " << s.checkpoint << ": success " << std::fixed << std::setprecision(2)
                << s.success_rate << " [" << s.success_ci95.first << ", " << s.success_ci95.second << "] over "
                << s.episodes << " rollouts; duration " << std::setprecision(1) << s.duration_mean_steps << " ± "
                << s.duration_std_steps << " steps; " << s.wall_s << " s\n";
      return 0;
    };
  });
}

}  // namespace lookat::cli
