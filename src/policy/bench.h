// The policy's benchmark (lookat bench policy, the GPU check): training and
// sampling on synthetic data of a preset's shapes. Free of libtorch headers.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "policy/config.h"

namespace lookat::policy {

struct BenchResult {
  std::string preset;
  std::string obs;
  long params = 0;               ///< every trained parameter (encoder + U-Net)
  double train_samples_per_s = 0;
  double infer_ms_ddim = 0;      ///< one chunk, batch 1
  int ddim_steps = 0;
  double infer_ms_ddpm = 0;      ///< one chunk, batch 1, all training steps
  std::string head = "diffusion";
  double infer_ms_flow = 0;      ///< one chunk, batch 1, flow_steps (the flow head)
  int flow_steps = 0;
  int batch = 0;
  int threads = 0;
  int image_size = 0;            ///< 0 without images
  std::string device = "cpu";
  double step_ms = 0;  ///< one training step, end to end
  /// The step's parts, each timed on its own (ms): draws, encoder_forward,
  /// unet_forward, unet_backward, encoder_backward, optimizer, ema.
  std::vector<std::pair<std::string, double>> step_parts_ms;
  /// The same parts' convolution and matrix-product GFLOP (FlopCounter: a
  /// multiply-add counts 2; elementwise work is not counted), from one more step.
  std::vector<std::pair<std::string, double>> step_parts_gflop;
  std::string precision = "fp32";
  double gemm_gflops = 0, conv2d_gflops = 0;  ///< the machine's measured kernel rates at these threads
};

/// \brief Trains and samples on synthetic data of the right shapes: robot state
/// and actions of `dim` (10: L_E), image_size x image_size images in image mode.
BenchResult bench(const PolicyConfig& config, const std::string& preset_name, int batch, int dim, int image_size);

/// \brief The result as one JSON object (bench policy --json; the GPU check):
/// rates to 0.1 samples/s, times to 0.01 ms.
std::string to_json(const BenchResult& result);

}  // namespace lookat::policy
