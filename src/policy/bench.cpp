#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>

#include "base/cpu.h"
#include "policy/adamw.h"
#include "policy/diffusion.h"
#include "policy/flop_counter.h"
#include "policy/bench.h"

namespace lookat::policy {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

Shapes shapes_for(const PolicyConfig& c, int state_dim, int action_dim, int image_size) {
  Shapes s{state_dim, action_dim, 0, 0};
  if (c.obs == ObsMode::image) s.image_height = s.image_width = image_size;
  return s;
}

// The machine's rates for the kernels a training step is made of, at the
// threads configured: an fp32 GEMM (OpenBLAS through libtorch) and a 3x3
// convolution forward (oneDNN), in GFLOP/s.
double measured_gemm_gflops() {
  torch::NoGradGuard no_grad;
  const torch::Tensor a = torch::rand({1024, 1024}), b = torch::rand({1024, 1024});
  (void)torch::mm(a, b);
  const int repeats = 10;
  const auto t0 = Clock::now();
  for (int i = 0; i < repeats; ++i) (void)torch::mm(a, b);
  return repeats * 2.0 * 1024 * 1024 * 1024 / (ms_since(t0) * 1e6);
}

double measured_conv2d_gflops() {
  torch::NoGradGuard no_grad;
  torch::nn::Conv2d conv(torch::nn::Conv2dOptions(64, 64, 3).padding(1).bias(false));
  const torch::Tensor x = torch::rand({32, 64, 42, 42});
  (void)conv(x);
  const int repeats = 5;
  const auto t0 = Clock::now();
  for (int i = 0; i < repeats; ++i) (void)conv(x);
  return repeats * 2.0 * 32 * 64 * 42 * 42 * 64 * 9 / (ms_since(t0) * 1e6);
}

}  // namespace

BenchResult bench(const PolicyConfig& c, const std::string& preset_name, int batch, int dim, int image_size) {
  configure_runtime(c.threads);
  torch::manual_seed(c.seed);
  const Shapes shapes = shapes_for(c, dim, dim, image_size);
  DiffusionPolicy model(c, shapes), ema(c, shapes);
  Ema averager(model, ema, c.ema_power, c.ema_max_decay);
  torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(c.lr).weight_decay(c.weight_decay));
  const torch::Tensor images =
      c.obs == ObsMode::image ? torch::randint(0, 256, {batch, c.n_obs_steps, image_size, image_size, 3}, torch::kUInt8) : torch::Tensor();
  const torch::Tensor states = torch::rand({batch, c.n_obs_steps, dim}) * 2 - 1;
  const torch::Tensor actions = torch::rand({batch, c.horizon, dim}) * 2 - 1;
  std::uint64_t next_key = 0;
  const auto next_keys = [&] {  // each sample's own draws, as the trainer keys them
    std::vector<std::uint64_t> keys(batch);
    for (auto& k : keys) k = next_key++;
    return keys;
  };
  int step = 0;
  const auto train_step = [&] {
    // As in training (trainer.cpp): each sample's draws from its own
    // generator, the optimiser's step, the EMA's update, the loss read back.
    optimizer.zero_grad();
    const torch::Tensor loss = model->loss(images, states, actions, draw_training(c, shapes, next_keys()));
    loss.backward();
    adamw_step(optimizer);
    averager.update(++step);
    (void)loss.item<double>();
  };
  // Warm-up: allocations, OpenMP threads and oneDNN's kernels settle over the
  // first few steps; timing from the second step on made the benchmark read
  // slower than an epoch of real training.
  for (int i = 0; i < 5; ++i) train_step();
  const int steps = 20;
  auto t0 = Clock::now();
  for (int i = 0; i < steps; ++i) train_step();
  const double step_ms = ms_since(t0) / steps;
  // The same step in its parts, each timed on its own. The U-Net's backward
  // stops at the condition (a leaf of its own), whose gradient the encoder's
  // backward then takes: the gradients of the whole step, in two pieces.
  // A step in its parts; after each, `part(name, since)` is told where it ended.
  const auto one_step_in_parts = [&](const std::function<void(const char*, Clock::time_point)>& part) {
    auto t = Clock::now();
    const TrainingDraws draws = draw_training(c, shapes, next_keys());
    part("draws", t);
    t = Clock::now();
    optimizer.zero_grad();
    const torch::Tensor cond = model->condition(images, states, draws.crop_offsets);
    part("encoder_forward", t);
    t = Clock::now();
    const torch::Tensor cond_leaf = cond.detach().requires_grad_(cond.requires_grad());
    const torch::Tensor loss = model->denoising_loss(cond_leaf, actions, draws);
    part("unet_forward", t);
    t = Clock::now();
    loss.backward();
    part("unet_backward", t);
    t = Clock::now();
    if (cond.requires_grad()) cond.backward(cond_leaf.grad());
    part("encoder_backward", t);
    t = Clock::now();
    adamw_step(optimizer);
    part("optimizer", t);
    t = Clock::now();
    averager.update(++step);
    (void)loss.item<double>();
    part("ema", t);
  };
  BenchResult r;
  const auto add_to = [](std::vector<std::pair<std::string, double>>& parts, const char* name, double value) {
    for (auto& [n, v] : parts) {
      if (n == name) return void(v += value);
    }
    parts.emplace_back(name, value);
  };
  for (int i = 0; i < steps; ++i) {
    one_step_in_parts([&](const char* name, Clock::time_point since) { add_to(r.step_parts_ms, name, ms_since(since)); });
  }
  {
    // One more step, untimed (the counter's callback costs time), for the FLOPs of each part.
    FlopCounter counter;
    one_step_in_parts([&](const char* name, Clock::time_point) { add_to(r.step_parts_gflop, name, counter.take() / 1e9); });
  }
  for (auto& [name, ms] : r.step_parts_ms) ms /= steps;
  r.step_ms = step_ms;
  r.precision = to_string(resolved_precision(c));
  r.gemm_gflops = measured_gemm_gflops();
  r.conv2d_gflops = measured_conv2d_gflops();
  r.preset = preset_name;
  r.obs = to_string(c.obs);
  r.params = count_parameters(*model);
  r.train_samples_per_s = batch / (step_ms / 1000.0);
  r.batch = batch;
  r.threads = c.threads;
  r.image_size = shapes.image_height;
  model->eval();
  const torch::Tensor one_image = images.defined() ? images.slice(0, 0, 1) : torch::Tensor();
  const torch::Tensor one_state = states.slice(0, 0, 1);
  // .cpu(): on a GPU, a chunk is done when it is back on the host (a no-op on the CPU).
  // The median chunk: a chunk is short, and a shared machine's pauses would
  // move a mean of few.
  const auto chunk_ms = [&](const std::function<torch::Tensor()>& chunk, int repeats) {
    (void)chunk().cpu();
    std::vector<double> ms;
    for (int i = 0; i < repeats; ++i) {
      const auto t = Clock::now();
      (void)chunk().cpu();
      ms.push_back(ms_since(t));
    }
    std::nth_element(ms.begin(), ms.begin() + repeats / 2, ms.end());
    return ms[repeats / 2];
  };
  r.head = to_string(c.head);
  if (c.head == Head::flow) {
    r.flow_steps = c.flow_steps;
    r.infer_ms_flow = chunk_ms([&] { return model->sample_flow(one_image, one_state, c.flow_steps); }, 31);
  } else {
    r.ddim_steps = c.ddim_steps;
    r.infer_ms_ddim = chunk_ms([&] { return model->sample_diffusion(one_image, one_state, true, c.ddim_steps); }, 31);
    r.infer_ms_ddpm = chunk_ms([&] { return model->sample_diffusion(one_image, one_state, false, c.ddim_steps); }, 1);
  }
  r.device = to_string(c.device);
  return r;
}

std::string to_json(const BenchResult& r) {
  const auto round2 = [](double v) { return std::round(v * 100) / 100; };
  nlohmann::json parts = nlohmann::json::object(), gflop = nlohmann::json::object(), rates = nlohmann::json::object();
  for (const auto& [name, ms] : r.step_parts_ms) parts[name] = round2(ms);
  // The parts that run convolutions or matrix products, with their attained rate.
  for (const auto& [name, g] : r.step_parts_gflop) {
    if (g <= 0) continue;
    gflop[name] = std::round(g * 1000) / 1000;
    for (const auto& [n, ms] : r.step_parts_ms) {
      if (n == name && ms > 0) rates[name] = std::round(g / (ms / 1000) * 10) / 10;
    }
  }
  const base::CpuDescription& cpu = base::this_cpu();
  nlohmann::json j{{"preset", r.preset},
                   {"step_ms", round2(r.step_ms)},
                   {"step_parts_ms", parts},
                   {"step_parts_gflop", gflop},
                   {"step_parts_gflop_per_s", rates},
                   {"precision", r.precision},
                   {"cpu", {{"model", cpu.model}, {"cores", cpu.cores}, {"features", cpu.features}}},
                   {"machine_gflops", {{"gemm_fp32_1024", std::round(r.gemm_gflops)},
                                       {"conv2d_fp32_3x3_64ch", std::round(r.conv2d_gflops)}}},
                   {"obs", r.obs},
                   {"params", r.params},
                   {"train_samples_per_s", std::round(r.train_samples_per_s * 10) / 10},
                   {"head", r.head},
                   {"batch", r.batch},
                   {"image_size", r.image_size},
                   {"threads", r.threads},
                   {"device", r.device}};
  // The chunk's latency by the head's samplers.
  if (r.head == "flow") {
    j["flow_steps"] = r.flow_steps;
    j["infer_ms_flow"] = round2(r.infer_ms_flow);
  } else {
    j["ddim_steps"] = r.ddim_steps;
    j["infer_ms_ddim"] = round2(r.infer_ms_ddim);
    j["infer_ms_ddpm"] = round2(r.infer_ms_ddpm);
  }
  return j.dump();
}

}  // namespace lookat::policy
