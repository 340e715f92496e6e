#include "policy/adamw.h"

#include <ATen/Parallel.h>

#include <cmath>

namespace lookat::policy {
namespace {

// Elements a thread takes at least.
constexpr int64_t kGrain = 32768;

struct StepScalars {
  float decay;        // 1 - lr weight_decay
  float beta1, one_minus_beta1;
  float beta2, one_minus_beta2;
  float sqrt_bias_correction2;
  float eps;
  float minus_step_size;  // -lr / bias_correction1
};

// The order of libtorch's operations, each rounded to float as there.
__attribute__((target_clones("avx512f", "avx2", "default")))
void adamw_kernel(float* p, const float* g, float* m, float* v, int64_t n, StepScalars s) {
#pragma omp simd
  for (int64_t i = 0; i < n; ++i) {
    const float param = p[i] * s.decay;
    const float avg = m[i] * s.beta1 + s.one_minus_beta1 * g[i];
    const float avg_sq = v[i] * s.beta2 + s.one_minus_beta2 * g[i] * g[i];
    const float denom = std::sqrt(avg_sq) / s.sqrt_bias_correction2 + s.eps;
    m[i] = avg;
    v[i] = avg_sq;
    p[i] = param + s.minus_step_size * (avg / denom);
  }
}

bool fusable(const torch::Tensor& p) {
  return p.device().is_cpu() && p.scalar_type() == torch::kFloat && p.is_contiguous() && p.grad().is_contiguous() &&
         !p.grad().is_sparse();
}

}  // namespace

void adamw_step(torch::optim::AdamW& optimizer) {
  for (const auto& group : optimizer.param_groups()) {
    const auto& options = static_cast<const torch::optim::AdamWOptions&>(group.options());
    for (const auto& p : group.params()) {
      if (p.grad().defined() && (options.amsgrad() || !fusable(p))) {
        optimizer.step();
        return;
      }
    }
  }
  torch::NoGradGuard no_grad;
  auto& state = optimizer.state();
  for (const auto& group : optimizer.param_groups()) {
    const auto& options = static_cast<const torch::optim::AdamWOptions&>(group.options());
    for (const auto& p : group.params()) {
      if (!p.grad().defined()) continue;
      // libtorch's key for a parameter's state, so that its serialisation finds it.
      const std::string key = c10::guts::to_string(p.unsafeGetTensorImpl());
      auto found = state.find(key);
      if (found == state.end()) {
        auto fresh = std::make_unique<torch::optim::AdamWParamState>();
        fresh->step(0);
        fresh->exp_avg(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        fresh->exp_avg_sq(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        found = state.emplace(key, std::move(fresh)).first;
      }
      auto& s = static_cast<torch::optim::AdamWParamState&>(*found->second);
      s.step(s.step() + 1);
      const auto [beta1, beta2] = options.betas();
      const double bias_correction1 = 1 - std::pow(beta1, s.step());
      const double bias_correction2 = 1 - std::pow(beta2, s.step());
      const StepScalars scalars{static_cast<float>(1 - options.lr() * options.weight_decay()),
                                static_cast<float>(beta1),
                                static_cast<float>(1 - beta1),
                                static_cast<float>(beta2),
                                static_cast<float>(1 - beta2),
                                static_cast<float>(std::sqrt(bias_correction2)),
                                static_cast<float>(options.eps()),
                                static_cast<float>(-options.lr() / bias_correction1)};
      float* param = p.data_ptr<float>();
      const float* grad = p.grad().data_ptr<float>();
      float* avg = s.exp_avg().data_ptr<float>();
      float* avg_sq = s.exp_avg_sq().data_ptr<float>();
      at::parallel_for(0, p.numel(), kGrain, [&](int64_t begin, int64_t end) {
        adamw_kernel(param + begin, grad + begin, avg + begin, avg_sq + begin, end - begin, scalars);
      });
    }
  }
}

}  // namespace lookat::policy
