// What a CUDA machine is checked for before it trains (lookat-gpu-check).
#pragma once

#include <string>

namespace lookat::policy {

/// What scripts/gpu-check.sh asks of a CUDA machine (lookat-gpu-check).
struct GpuCheckOptions {
  std::string preset = "paper";
  std::string obs = "image";
  int image_size = 96;
  int batch = 64;
  int train_steps = 20;  ///< short training on the GPU, on one synthetic batch
  bool allow_cpu = false;  ///< without CUDA, run the same checks on the CPU (a test of the check itself)
};
/// \brief On the first CUDA device: one batch's loss and gradients against
/// the CPU's from the same weights and draws, a short training whose loss
/// must fall, and the benchmark. Returns the JSON report; throws naming the
/// problem when there is no CUDA (unless allow_cpu) or a check fails.
std::string gpu_check(const GpuCheckOptions& options);

}  // namespace lookat::policy
