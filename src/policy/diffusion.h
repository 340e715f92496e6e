// The diffusion policy model: observation encoder + conditional U-Net, the
// DDPM training loss (epsilon prediction) and DDPM / DDIM sampling
// (policy/schedule.h). Internal to policy.
#pragma once

#include <torch/torch.h>

#include "policy/network.h"
#include "policy/schedule.h"

namespace lookat::policy {

struct Shapes {
  int state_dim = 0;   ///< robot state in the space (+ object state in obs=state mode)
  int action_dim = 0;  ///< the space's dimension
  int image_height = 0, image_width = 0;  ///< 0 in obs=state mode
};

struct DiffusionPolicyImpl : torch::nn::Module {
  DiffusionPolicyImpl(const PolicyConfig& config, const Shapes& shapes);

  /// \param images (B, n_obs, H, W, 3) uint8, or undefined in state mode
  /// \param states (B, n_obs, state_dim), normalised
  torch::Tensor condition(const torch::Tensor& images, const torch::Tensor& states, bool training);
  /// Mean squared error of the predicted noise; actions (B, horizon, action_dim), normalised.
  torch::Tensor loss(const torch::Tensor& images, const torch::Tensor& states, const torch::Tensor& actions);
  /// Denoises a chunk (B, horizon, action_dim) from Gaussian noise. With one
  /// generator per batch row, all its noise (the start, and DDPM's at each
  /// step) comes from that row's generator; else from the global one.
  torch::Tensor sample(const torch::Tensor& images, const torch::Tensor& states, bool ddim, int ddim_steps,
                       std::vector<at::Generator> generators = {});
  /// One update rule applied to x_t with predicted noise eps (exposed for tests).
  torch::Tensor ddim_step(const torch::Tensor& x, const torch::Tensor& eps, int t, int t_prev) const;
  /// `noise` is DDPM's fresh noise for this step (like x; unused at t = 0).
  torch::Tensor ddpm_step(const torch::Tensor& x, const torch::Tensor& eps, int t, const torch::Tensor& noise) const;

  PolicyConfig config;
  Shapes shapes;
  NoiseSchedule schedule;
  torch::Device device;  ///< where the weights live; inputs are moved here
  ImageEncoder encoder{nullptr};
  ConditionalUnet1d unet{nullptr};
};
TORCH_MODULE(DiffusionPolicy);

/// Exponential moving average of the weights (Diffusion Policy's EMAModel):
/// decay = min(max_decay, 1 - (1 + step)^-power).
class Ema {
 public:
  Ema(DiffusionPolicy& model, DiffusionPolicy& averaged, double power, double max_decay);
  void update(int step);
  static double decay_at(int step, double power, double max_decay);

 private:
  DiffusionPolicy& model_;
  DiffusionPolicy& averaged_;
  double power_, max_decay_;
};

/// Threads, and glibc's malloc kept from returning memory to the OS after
/// every step (measured: up to 6x slower training otherwise).
void configure_runtime(int threads);

/// The torch device of a config's `device` ("cpu", "cuda", "cuda:1"); throws
/// when CUDA is asked for and this libtorch has none.
torch::Device device_of(const PolicyConfig& config);

}  // namespace lookat::policy
