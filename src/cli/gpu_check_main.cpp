// lookat-gpu-check: the policy's checks on a CUDA machine, built alone with
// `cmake -DLOOKAT_POLICY_ONLY=ON` (scripts/gpu-check.sh); prints one JSON object.
#include <CLI/CLI.hpp>
#include <iostream>

#include "policy/gpu_check.h"

int main(int argc, char** argv) {
  CLI::App app("The diffusion policy on CUDA against the CPU: one batch's loss and gradients, a short training, "
               "and bench policy; prints JSON");
  lookat::policy::GpuCheckOptions o;
  app.add_option("--preset", o.preset, "policy preset")->capture_default_str();
  app.add_option("--obs", o.obs, "image|privileged|visible")->capture_default_str();
  app.add_option("--image", o.image_size, "image width and height in px")->capture_default_str()->check(CLI::Range(16, 1024));
  app.add_option("--batch", o.batch, "batch")->capture_default_str()->check(CLI::Range(1, 4096));
  app.add_option("--train-steps", o.train_steps, "training steps on the GPU")->capture_default_str()->check(CLI::Range(2, 100000));
  app.add_flag("--allow-cpu", o.allow_cpu, "without CUDA, run the checks on the CPU (to test the check)");
  CLI11_PARSE(app, argc, argv);
  try {
    std::cout << lookat::policy::gpu_check(o) << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "lookat-gpu-check: error: " << e.what() << "\n";
    return 1;
  }
}
