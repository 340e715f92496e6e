// `lookat bench env`: environments stepped by env::VectorEnv in C++, the
// baseline of the Python module's vector environment (bench/python_bindings.py
// steps the same environments through lookat.make_vec_env and compares).
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "env/vector_env.h"

namespace lookat::cli {

void add_bench_env_command(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand("env",
                                   "Vector environment steps/s in C++ (every environment holding its start pose), the\n"
                                   "baseline of bench/python_bindings.py. Prints JSON.");
  struct Options {
    std::string task = "pick_place", space = "L_E", obs = "image";
    int envs = 4, threads = 2, steps = 200, image_size = 96;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--task", o->task, "task")->capture_default_str();
  cmd->add_option("--space", o->space, "state-action space")->capture_default_str();
  cmd->add_option("--obs", o->obs, "image, privileged or visible")->capture_default_str();
  cmd->add_option("--envs", o->envs, "environments")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--threads", o->threads, "worker threads")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--steps", o->steps, "steps of every environment")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--image-size", o->image_size, "square images")->capture_default_str();
  cmd->callback([&action, o] {
    action = [o] {
      static const robot::RobotModel model = robot::default_model();
      env::EnvOptions options;
      options.task = o->task;
      options.model = &model;
      options.space = &spaces::by_name(o->space);
      options.obs = observation::parse_obs_mode(o->obs);
      options.image_size = o->image_size;
      options.max_steps = o->steps + 1;  // no episode ends while timed
      env::VectorEnv envs(options, o->envs, o->threads);
      std::vector<std::uint64_t> seeds;
      for (int i = 0; i < o->envs; ++i) seeds.push_back(static_cast<std::uint64_t>(i));
      std::vector<Eigen::VectorXd> hold;
      for (const env::EnvStep& s : envs.reset(seeds)) hold.push_back(s.observation.state.head(options.space->dim));
      envs.step(hold);  // warm-up: GL contexts, first renders
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 1; k < o->steps; ++k) envs.step(hold);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const nlohmann::json out = {{"bench", "env"},          {"task", o->task},
                                  {"space", o->space},        {"obs", o->obs},
                                  {"envs", o->envs},          {"threads", o->threads},
                                  {"image_size", o->image_size}, {"steps", o->steps - 1},
                                  {"seconds", s},             {"env_steps_per_s", (o->steps - 1) * o->envs / s}};
      std::cout << out.dump() << "\n";
      return 0;
    };
  });
}

}  // namespace lookat::cli
