#include "policy/diffusion.h"


#include <malloc.h>

#include <algorithm>
#include <cmath>

namespace lookat::policy {

torch::Device device_of(const PolicyConfig& config) {
  const torch::Device device = config.device.cuda ? torch::Device(torch::kCUDA, static_cast<c10::DeviceIndex>(config.device.index))
                                                  : torch::Device(torch::kCPU);
  if (device.is_cuda() && !torch::cuda::is_available()) {
    throw std::invalid_argument("device=" + to_string(config.device) +
                                ", but this libtorch has no CUDA (Debian's is CPU-only); build lookat against a CUDA "
                                "libtorch (cmake -DTorch_DIR=...) or use device=cpu");
  }
  return device;
}

DiffusionPolicyImpl::DiffusionPolicyImpl(const PolicyConfig& c, const Shapes& s)
    : config(c), shapes(s), schedule(c.num_train_timesteps), device(device_of(c)) {
  int per_step = s.state_dim;
  if (c.obs == ObsMode::image) {
    encoder = register_module("encoder", ImageEncoder(c, static_cast<int>(crop_extent(s.image_height, c.crop_ratio)),
                                                      static_cast<int>(crop_extent(s.image_width, c.crop_ratio))));
    per_step += encoder->feature_dim;
  }
  unet = register_module("unet", ConditionalUnet1d(s.action_dim, per_step * c.n_obs_steps, c));
  to(device);
}

TrainingDraws draw_training(const PolicyConfig& config, const Shapes& shapes, const std::vector<std::uint64_t>& keys) {
  const int64_t B = static_cast<int64_t>(keys.size());
  const bool images = shapes.image_height > 0;
  const int64_t h = crop_extent(shapes.image_height, config.crop_ratio), w = crop_extent(shapes.image_width, config.crop_ratio);
  const auto integers = torch::TensorOptions().dtype(torch::kLong);
  std::vector<int64_t> steps, offsets;
  std::vector<torch::Tensor> noise;
  for (int64_t b = 0; b < B; ++b) {
    at::Generator g = at::detail::createCPUGenerator(keys[b]);
    const auto uniform = [&](int64_t end) { return torch::randint(0, end, {1}, g, integers).item<int64_t>(); };
    // In this order: the crop of each observed frame, the step, the noise.
    for (int k = 0; images && k < config.n_obs_steps; ++k) {
      offsets.push_back(uniform(shapes.image_height - h + 1));
      offsets.push_back(uniform(shapes.image_width - w + 1));
    }
    steps.push_back(uniform(config.num_train_timesteps));
    noise.push_back(torch::randn({config.horizon, shapes.action_dim}, g, torch::TensorOptions()));
  }
  TrainingDraws d;
  d.timesteps = torch::tensor(steps, integers);
  d.noise = torch::stack(noise);
  if (images) d.crop_offsets = torch::tensor(offsets, integers).view({B * config.n_obs_steps, 2});
  return d;
}

torch::Tensor DiffusionPolicyImpl::condition(const torch::Tensor& images, const torch::Tensor& states,
                                             const torch::Tensor& crop_offsets) {
  const int64_t B = states.size(0), n = states.size(1);
  torch::Tensor per_step = states.to(device);
  if (encoder) {
    const torch::Tensor flat = images.reshape({B * n, images.size(2), images.size(3), 3});
    const torch::Tensor crops = crop_images(flat, config.crop_ratio, crop_offsets).to(device);
    const torch::Tensor features = encoder(crops).view({B, n, -1});
    per_step = torch::cat({features, per_step}, 2);
  }
  return per_step.reshape({B, -1});
}

torch::Tensor DiffusionPolicyImpl::loss(const torch::Tensor& images, const torch::Tensor& states,
                                        const torch::Tensor& actions, const TrainingDraws& draws) {
  return denoising_loss(condition(images, states, draws.crop_offsets), actions, draws);
}

torch::Tensor DiffusionPolicyImpl::denoising_loss(const torch::Tensor& cond, const torch::Tensor& actions,
                                                  const TrainingDraws& draws) {
  const int64_t B = actions.size(0);
  const torch::Tensor clean = actions.to(device);
  const torch::Tensor noise = draws.noise.to(device);
  const torch::Tensor steps = draws.timesteps.to(device);
  if (config.head == Head::flow) {
    // Flow matching (rectified flow): on the straight path from noise (time 0)
    // to the chunk (time 1), the velocity is clean - noise everywhere.
    const torch::Tensor time = flow_time(steps).view({B, 1, 1});
    const torch::Tensor on_path = (1 - time) * noise + time * clean;
    return torch::mse_loss(unet(on_path, steps, cond), clean - noise);
  }
  const torch::Tensor abar = torch::tensor(schedule.alphas_cumprod(), torch::kDouble)
                                 .to(device, torch::kFloat)
                                 .index_select(0, steps)
                                 .view({B, 1, 1});
  const torch::Tensor noisy = abar.sqrt() * clean + (1 - abar).sqrt() * noise;
  return torch::mse_loss(unet(noisy, steps, cond), noise);
}

torch::Tensor DiffusionPolicyImpl::ddim_step(const torch::Tensor& x, const torch::Tensor& eps, int t, int t_prev) const {
  const double abar = schedule.alpha_bar(t), abar_prev = schedule.alpha_bar(t_prev);
  torch::Tensor x0 = (x - std::sqrt(1 - abar) * eps) / std::sqrt(abar);
  if (config.clip_sample) x0 = x0.clamp(-1, 1);
  const torch::Tensor eps_clipped = (x - std::sqrt(abar) * x0) / std::sqrt(1 - abar);
  return std::sqrt(abar_prev) * x0 + std::sqrt(1 - abar_prev) * eps_clipped;
}

torch::Tensor DiffusionPolicyImpl::ddpm_step(const torch::Tensor& x, const torch::Tensor& eps, int t,
                                             const torch::Tensor& noise) const {
  const double abar = schedule.alpha_bar(t);
  torch::Tensor x0 = (x - std::sqrt(1 - abar) * eps) / std::sqrt(abar);
  if (config.clip_sample) x0 = x0.clamp(-1, 1);
  const NoiseSchedule::DdpmCoefficients k = schedule.ddpm(t);
  torch::Tensor prev = k.x0 * x0 + k.xt * x;
  if (t > 0) prev = prev + k.sigma * noise;
  return prev;
}

torch::Tensor DiffusionPolicyImpl::flow_time(const torch::Tensor& steps) const {
  return (steps.to(torch::kFloat) + 0.5) / schedule.train_timesteps();
}

double DiffusionPolicyImpl::flow_step(double time) const {
  const int train_steps = schedule.train_timesteps();
  return std::clamp(time * train_steps - 0.5, 0.0, train_steps - 1.0);
}

torch::Tensor DiffusionPolicyImpl::start_noise(int64_t B, std::vector<at::Generator>& generators) const {
  if (!generators.empty() && static_cast<int64_t>(generators.size()) != B) {
    throw std::invalid_argument("sample needs one generator per batch row");
  }
  if (generators.empty()) return torch::randn({B, config.horizon, shapes.action_dim}).to(device);
  std::vector<torch::Tensor> rows;
  for (at::Generator& g : generators) rows.push_back(torch::randn({1, config.horizon, shapes.action_dim}, g, torch::TensorOptions()));
  return torch::cat(rows, 0).to(device);
}

torch::Tensor DiffusionPolicyImpl::sample(const torch::Tensor& images, const torch::Tensor& states,
                                          std::vector<at::Generator> generators) {
  if (config.head == Head::flow) return sample_flow(images, states, config.flow_steps, std::move(generators));
  return sample_diffusion(images, states, config.inference == Inference::ddim, config.ddim_steps, std::move(generators));
}

torch::Tensor DiffusionPolicyImpl::sample_diffusion(const torch::Tensor& images, const torch::Tensor& states, bool ddim,
                                                    int ddim_steps, std::vector<at::Generator> generators) {
  if (config.head != Head::diffusion) throw std::logic_error("a flow head's policy has no diffusion sampler");
  torch::NoGradGuard no_grad;
  const int64_t B = states.size(0);
  const torch::Tensor cond = condition(images, states, torch::Tensor());
  torch::Tensor x = start_noise(B, generators);
  const auto eps_at = [&](int t) { return unet(x, torch::full({B}, t, torch::kLong).to(device), cond); };
  if (ddim) {
    const std::vector<int> steps = schedule.ddim_timesteps(ddim_steps);
    const int ratio = schedule.train_timesteps() / ddim_steps;
    for (int t : steps) x = ddim_step(x, eps_at(t), t, t - ratio);
  } else {
    for (int t = schedule.train_timesteps() - 1; t >= 0; --t) {
      const torch::Tensor eps = eps_at(t);
      x = ddpm_step(x, eps, t, t > 0 ? start_noise(B, generators) : torch::Tensor());
    }
  }
  return x.to(torch::kCPU);
}

torch::Tensor DiffusionPolicyImpl::sample_flow(const torch::Tensor& images, const torch::Tensor& states, int steps,
                                               std::vector<at::Generator> generators) {
  if (config.head != Head::flow) throw std::logic_error("a diffusion head's policy has no flow sampler");
  if (steps < 1) throw std::invalid_argument("the flow needs at least one step");
  torch::NoGradGuard no_grad;
  const int64_t B = states.size(0);
  const torch::Tensor cond = condition(images, states, torch::Tensor());
  torch::Tensor x = start_noise(B, generators);
  for (int k = 0; k < steps; ++k) {
    // Euler from time k / steps, told to the U-Net as the training step of that time.
    const double step = flow_step(static_cast<double>(k) / steps);
    x = x + unet(x, torch::full({B}, step, torch::kFloat).to(device), cond) / steps;
  }
  if (config.clip_sample) x = x.clamp(-1, 1);
  return x.to(torch::kCPU);
}

Ema::Ema(DiffusionPolicy& model, DiffusionPolicy& averaged, double power, double max_decay)
    : model_(model), averaged_(averaged), power_(power), max_decay_(max_decay) {}

double Ema::decay_at(int step, double power, double max_decay) {
  if (step <= 0) return 0.0;
  return std::clamp(1.0 - std::pow(1.0 + step, -power), 0.0, max_decay);
}

void Ema::update(int step) {
  torch::NoGradGuard no_grad;
  const double decay = decay_at(step, power_, max_decay_);
  auto source = model_->parameters();
  auto target = averaged_->parameters();
  for (size_t i = 0; i < source.size(); ++i) target[i].mul_(decay).add_(source[i], 1.0 - decay);
  auto source_buffers = model_->buffers();
  auto target_buffers = averaged_->buffers();
  for (size_t i = 0; i < source_buffers.size(); ++i) target_buffers[i].copy_(source_buffers[i]);
}

void configure_runtime(int threads) {
  torch::set_num_threads(threads);
  ::mallopt(M_MMAP_MAX, 0);
  ::mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
}

}  // namespace lookat::policy
