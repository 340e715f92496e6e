#include "policy/schedule.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace lookat::policy {

NoiseSchedule::NoiseSchedule(int T) {
  const auto alpha_bar = [](double t) {
    const double c = std::cos((t + 0.008) / 1.008 * std::numbers::pi / 2);
    return c * c;
  };
  double product = 1.0;
  for (int i = 0; i < T; ++i) {
    const double beta = std::min(1.0 - alpha_bar(static_cast<double>(i + 1) / T) / alpha_bar(static_cast<double>(i) / T), 0.999);
    betas_.push_back(beta);
    product *= 1.0 - beta;
    alphas_cumprod_.push_back(product);
  }
}

std::vector<int> NoiseSchedule::ddim_timesteps(int steps) const {
  const int ratio = train_timesteps() / steps;
  std::vector<int> out;
  for (int i = steps - 1; i >= 0; --i) out.push_back(i * ratio);
  return out;
}

NoiseSchedule::DdpmCoefficients NoiseSchedule::ddpm(int t) const {
  const double abar = alpha_bar(t), abar_prev = alpha_bar(t - 1);
  const double alpha = abar / abar_prev, beta = 1.0 - alpha;
  const double variance = t > 0 ? std::max((1.0 - abar_prev) / (1.0 - abar) * beta, 1e-20) : 0.0;
  return {std::sqrt(abar_prev) * beta / (1.0 - abar), std::sqrt(alpha) * (1.0 - abar_prev) / (1.0 - abar),
          std::sqrt(variance)};
}

}  // namespace lookat::policy
