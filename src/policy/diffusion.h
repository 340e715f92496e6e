// The diffusion policy model: observation encoder + conditional U-Net, the
// DDPM training loss (epsilon prediction) and DDPM / DDIM sampling
// (policy/schedule.h), or a flow-matching head (the velocity along a straight
// path from noise to the chunk, a few Euler steps to sample). Internal to policy.
#pragma once

#include <torch/torch.h>

#include "policy/network.h"
#include "policy/schedule.h"

namespace lookat::policy {

struct Shapes {
  int state_dim = 0;   ///< robot state in the space (+ object state when privileged)
  int action_dim = 0;  ///< the space's dimension
  int image_height = 0, image_width = 0;  ///< 0 without images
};

/// The random draws of one training batch. Each sample's come from its own
/// generator, seeded by its key (the trainer's: seed, pass and window), so a
/// sample gets the same draws whatever batch or rank it lands in.
struct TrainingDraws {
  torch::Tensor timesteps;     ///< (B) long, in [0, num_train_timesteps)
  torch::Tensor noise;         ///< (B, horizon, action_dim)
  torch::Tensor crop_offsets;  ///< (B * n_obs_steps, 2) long: top, left; undefined without images
};
TrainingDraws draw_training(const PolicyConfig& config, const Shapes& shapes, const std::vector<std::uint64_t>& keys);

struct DiffusionPolicyImpl : torch::nn::Module {
  DiffusionPolicyImpl(const PolicyConfig& config, const Shapes& shapes);

  /// \param images (B, n_obs, H, W, 3) uint8, or undefined without images
  /// \param states (B, n_obs, state_dim), normalised
  /// \param crop_offsets (B * n_obs, 2) random crops in training; undefined: centre crops
  torch::Tensor condition(const torch::Tensor& images, const torch::Tensor& states, const torch::Tensor& crop_offsets);
  /// The head's loss (config.head): the mean squared error of the predicted
  /// noise (diffusion) or velocity (flow); actions (B, horizon, action_dim), normalised.
  torch::Tensor loss(const torch::Tensor& images, const torch::Tensor& states, const torch::Tensor& actions,
                     const TrainingDraws& draws);
  /// The U-Net's part of loss(): loss = denoising_loss(condition(...), actions, draws).
  torch::Tensor denoising_loss(const torch::Tensor& cond, const torch::Tensor& actions, const TrainingDraws& draws);
  /// A chunk (B, horizon, action_dim) by the config's head and sampler: the
  /// flow's flow_steps, or the diffusion's DDIM (ddim_steps) or DDPM. With one
  /// generator per batch row, all its noise (the start, and DDPM's at each
  /// step) comes from that row's generator; else from the global one.
  torch::Tensor sample(const torch::Tensor& images, const torch::Tensor& states,
                       std::vector<at::Generator> generators = {});
  /// The diffusion head's chunk, denoised from Gaussian noise by DDIM in
  /// ddim_steps or by DDPM in every training step.
  torch::Tensor sample_diffusion(const torch::Tensor& images, const torch::Tensor& states, bool ddim, int ddim_steps,
                                 std::vector<at::Generator> generators = {});
  /// The flow head's chunk: the velocity integrated from Gaussian noise
  /// (time 0) to the chunk (time 1) in `steps` Euler steps.
  torch::Tensor sample_flow(const torch::Tensor& images, const torch::Tensor& states, int steps,
                            std::vector<at::Generator> generators = {});
  /// One update rule applied to x_t with predicted noise eps (exposed for tests).
  torch::Tensor ddim_step(const torch::Tensor& x, const torch::Tensor& eps, int t, int t_prev) const;
  /// `noise` is DDPM's fresh noise for this step (like x; unused at t = 0).
  torch::Tensor ddpm_step(const torch::Tensor& x, const torch::Tensor& eps, int t, const torch::Tensor& noise) const;
  /// The flow head's time of training steps t (B): (t + 1/2) / num_train_timesteps,
  /// in (0, 1); the U-Net is told the step, so both heads embed time alike.
  torch::Tensor flow_time(const torch::Tensor& steps) const;
  /// flow_time's inverse: the (fractional) training step whose time is `time`,
  /// kept within the trained steps [0, num_train_timesteps - 1].
  double flow_step(double time) const;

  PolicyConfig config;
  Shapes shapes;
  NoiseSchedule schedule;
  torch::Device device;  ///< where the weights live; inputs are moved here
  ImageEncoder encoder{nullptr};
  ConditionalUnet1d unet{nullptr};

 private:
  torch::Tensor start_noise(int64_t batch, std::vector<at::Generator>& generators) const;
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
