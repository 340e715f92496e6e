// The DDPM noise schedule and the DDPM / DDIM update rules (Ho et al. 2020;
// Song et al. 2021), with the squared-cosine betas of Nichol & Dhariwal
// ("squaredcos_cap_v2") and epsilon prediction, as Diffusion Policy uses them.
// Scalars only; policy/diffusion.cpp applies them to tensors.
//
//   alpha_bar(t) = cos^2(((t / T) + 0.008) / 1.008 * pi / 2)
//   beta_i = min(1 - alpha_bar((i + 1) / T) / alpha_bar(i / T), 0.999)
//   alphas_cumprod[i] = prod_{j <= i} (1 - beta_j)
//   forward:  x_t = sqrt(abar_t) x_0 + sqrt(1 - abar_t) eps
//   x_0 from eps:  x0 = (x_t - sqrt(1 - abar_t) eps) / sqrt(abar_t), clipped to [-1, 1]
//   DDPM:  x_{t-1} = c0 x0 + ct x_t + sigma z,  c0 = sqrt(abar_{t-1}) beta_t / (1 - abar_t),
//          ct = sqrt(alpha_t) (1 - abar_{t-1}) / (1 - abar_t),  sigma^2 = (1 - abar_{t-1}) / (1 - abar_t) beta_t
//   DDIM (eta = 0): x_prev = sqrt(abar_prev) x0 + sqrt(1 - abar_prev) eps',
//          eps' = (x_t - sqrt(abar_t) x0) / sqrt(1 - abar_t), abar_prev = 1 past the last step
#pragma once

#include <vector>

namespace lookat::policy {

class NoiseSchedule {
 public:
  explicit NoiseSchedule(int train_timesteps);
  int train_timesteps() const { return static_cast<int>(betas_.size()); }
  const std::vector<double>& betas() const { return betas_; }
  const std::vector<double>& alphas_cumprod() const { return alphas_cumprod_; }
  /// abar at step t, with abar(-1) = 1.
  double alpha_bar(int t) const { return t < 0 ? 1.0 : alphas_cumprod_[t]; }
  /// DDIM's steps, "leading" spacing: e.g. T = 100, 10 steps: 90, 80, ..., 0.
  std::vector<int> ddim_timesteps(int steps) const;

  struct DdpmCoefficients {
    double x0, xt, sigma;
  };
  DdpmCoefficients ddpm(int t) const;

 private:
  std::vector<double> betas_;
  std::vector<double> alphas_cumprod_;
};

}  // namespace lookat::policy
