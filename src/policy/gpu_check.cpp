// lookat-gpu-check (scripts/gpu-check.sh): what a CUDA machine must show
// before the study trains on it. Free of the simulator and the datasets, so it
// builds against any libtorch on a machine without MuJoCo, NLopt or HDF5.
#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "policy/diffusion.h"
#include "policy/bench.h"
#include "policy/gpu_check.h"

namespace lookat::policy {
namespace {

// float32 on two devices: summation orders and kernels differ, not the maths.
constexpr double kLossTolerance = 1e-3;      // relative
constexpr double kGradientTolerance = 1e-2;  // largest difference over a parameter's largest gradient

struct SyntheticBatch {
  torch::Tensor images, states, actions;
  std::vector<std::uint64_t> keys;
};

SyntheticBatch synthetic_batch(const PolicyConfig& c, const Shapes& shapes, int batch) {
  torch::manual_seed(1);
  SyntheticBatch b;
  if (c.obs == ObsMode::image) {
    b.images = torch::randint(0, 256, {batch, c.n_obs_steps, shapes.image_height, shapes.image_width, 3}, torch::kUInt8);
  }
  b.states = torch::rand({batch, c.n_obs_steps, shapes.state_dim}) * 2 - 1;
  b.actions = torch::rand({batch, c.horizon, shapes.action_dim}) * 2 - 1;
  for (int i = 0; i < batch; ++i) b.keys.push_back(static_cast<std::uint64_t>(i));
  return b;
}

void copy_weights(DiffusionPolicy& from, DiffusionPolicy& to) {
  torch::NoGradGuard no_grad;
  const auto src = from->parameters(), dst = to->parameters();
  for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
  const auto src_b = from->buffers(), dst_b = to->buffers();
  for (size_t i = 0; i < src_b.size(); ++i) dst_b[i].copy_(src_b[i]);
}

}  // namespace

std::string gpu_check(const GpuCheckOptions& o) {
  PolicyConfig cpu = load_config(o.preset);
  cpu.obs = parse_obs_mode(o.obs);
  cpu.device = Device{false, -1};
  validate(cpu);
  const bool cuda = torch::cuda::is_available();
  nlohmann::json report = {{"libtorch", TORCH_VERSION},
                           {"cuda_available", cuda},
                           {"cuda_devices", cuda ? torch::cuda::device_count() : 0},
                           {"cudnn_available", cuda && torch::cuda::cudnn_is_available()},
                           {"preset", o.preset},
                           {"obs", o.obs}};
  if (!cuda && !o.allow_cpu) {
    throw std::runtime_error("no CUDA device: this libtorch (" + std::string(TORCH_VERSION) +
                             ") has no CUDA or sees no GPU; build with a CUDA libtorch (LOOKAT_TORCH_DIR) on an NVIDIA "
                             "machine, or pass --allow-cpu to run the same checks on the CPU");
  }
  PolicyConfig device = cpu;
  if (cuda) device.device = Device{true, 0};
  configure_runtime(cpu.threads);
  const Shapes shapes{10, 10, cpu.obs == ObsMode::image ? o.image_size : 0, cpu.obs == ObsMode::image ? o.image_size : 0};
  const SyntheticBatch b = synthetic_batch(cpu, shapes, o.batch);
  const TrainingDraws draws = draw_training(cpu, shapes, b.keys);  // drawn on the CPU for either device

  // 1. One batch from the same weights and draws, on the CPU and on the device.
  torch::manual_seed(cpu.seed);
  DiffusionPolicy on_cpu(cpu, shapes), on_device(device, shapes);
  copy_weights(on_cpu, on_device);
  const torch::Tensor loss_cpu = on_cpu->loss(b.images, b.states, b.actions, draws);
  loss_cpu.backward();
  const torch::Tensor loss_device = on_device->loss(b.images, b.states, b.actions, draws);
  loss_device.backward();
  const double l_cpu = loss_cpu.item<double>(), l_device = loss_device.item<double>();
  double worst_gradient = 0;
  const auto p_cpu = on_cpu->parameters(), p_device = on_device->parameters();
  for (size_t i = 0; i < p_cpu.size(); ++i) {
    const torch::Tensor g = p_cpu[i].grad(), h = p_device[i].grad().cpu();
    const double scale = std::max(g.abs().max().item<double>(), 1e-12);
    worst_gradient = std::max(worst_gradient, (g - h).abs().max().item<double>() / scale);
  }
  const double loss_difference = std::abs(l_cpu - l_device) / std::max(std::abs(l_cpu), 1e-12);
  report["same_batch"] = {{"loss_cpu", l_cpu},
                          {"loss_device", l_device},
                          {"loss_relative_difference", loss_difference},
                          {"gradient_worst_relative_difference", worst_gradient},
                          {"tolerances", {kLossTolerance, kGradientTolerance}}};

  // 2. A short training on the device: the loss on one batch must fall.
  torch::optim::AdamW optimizer(on_device->parameters(), torch::optim::AdamWOptions(device.lr).weight_decay(device.weight_decay));
  double first = 0, last = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int step = 0; step < o.train_steps; ++step) {
    optimizer.zero_grad();
    const torch::Tensor loss = on_device->loss(b.images, b.states, b.actions, draws);
    loss.backward();
    optimizer.step();
    (step == 0 ? first : last) = loss.item<double>();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report["training"] = {{"steps", o.train_steps}, {"first_loss", first}, {"last_loss", last},
                        {"samples_per_s", std::round(o.train_steps * o.batch / seconds * 10) / 10}};

  // 3. The benchmark, on the device.
  report["bench"] = nlohmann::json::parse(to_json(bench(device, o.preset, o.batch, 10, o.image_size)));

  std::string failed;
  if (!(loss_difference < kLossTolerance)) failed += " the loss differs from the CPU's;";
  if (!(worst_gradient < kGradientTolerance)) failed += " the gradients differ from the CPU's;";
  if (!(last < first)) failed += " the loss did not fall in training;";
  report["passed"] = failed.empty();
  if (!failed.empty()) throw std::runtime_error("GPU check failed:" + failed + " report: " + report.dump());
  return report.dump();
}

}  // namespace lookat::policy
