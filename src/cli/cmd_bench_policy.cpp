// `lookat bench policy`: training throughput and inference latency of the
// diffusion policy on synthetic data of the right shapes.
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "policy/bench.h"

namespace lookat::cli {

void add_bench_policy_command(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand("policy",
                                   "Diffusion policy speed on synthetic data (state and actions of 10 dims as L_E,\n"
                                   "square images of --image px): training samples/s at batch 64, ms per action chunk\n"
                                   "(DDIM, DDPM).");
  auto preset = std::make_shared<std::string>("cpu");
  auto obs = std::make_shared<std::string>();
  auto json_out = std::make_shared<bool>(false);
  auto batch = std::make_shared<int>(64);
  auto image = std::make_shared<int>(96);
  auto overrides = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--preset", *preset, "preset name or .yaml file")->capture_default_str();
  cmd->add_option("--obs", *obs, "image|privileged|visible (default: the preset's; the state is 10 numbers in each)");
  cmd->add_option("--image", *image, "image width and height in px")->capture_default_str()->check(CLI::Range(16, 1024));
  cmd->add_option("--batch", *batch, "training batch")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_flag("--json", *json_out, "print JSON");
  cmd->add_option("overrides", *overrides, "key=value settings");
  cmd->callback([&action, preset, obs, json_out, batch, image, overrides] {
    action = [=] {
      policy::PolicyConfig config = policy::load_config(*preset);
      if (!obs->empty()) config.obs = policy::parse_obs_mode(*obs);
      for (const auto& o : *overrides) policy::apply_override(config, o);
      const policy::BenchResult r = policy::bench(config, *preset, *batch, 10, *image);
      const nlohmann::json j = nlohmann::json::parse(policy::to_json(r));
      if (*json_out) {
        std::cout << j.dump() << std::endl;
      } else {
        std::cout << "preset " << r.preset << " (obs " << r.obs << "), " << r.params << " parameters, " << r.threads
                  << " threads\n  training   " << j["train_samples_per_s"] << " samples/s at batch " << r.batch
                  << "\n  inference  ";
        if (r.head == "flow") {
          std::cout << j["infer_ms_flow"] << " ms per chunk with the flow head's " << r.flow_steps << " steps\n";
        } else {
          std::cout << j["infer_ms_ddim"] << " ms per chunk with DDIM-" << r.ddim_steps << ", " << j["infer_ms_ddpm"]
                    << " ms with DDPM\n";
        }
      }
      return 0;
    };
  });
}

}  // namespace lookat::cli
