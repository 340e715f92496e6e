#include "policy/mish.h"

#include <ATen/Parallel.h>

#include "policy/mish_kernels.h"

namespace lookat::policy {
namespace {

// Elements a thread takes at least: below this, one thread is quicker.
constexpr int64_t kGrain = 16384;

torch::Tensor fused_forward(const torch::Tensor& x) {
  torch::Tensor y = torch::empty_like(x);
  const float* in = x.data_ptr<float>();
  float* out = y.data_ptr<float>();
  at::parallel_for(0, x.numel(), kGrain,
                   [&](int64_t begin, int64_t end) { mish_forward_kernel(in + begin, out + begin, end - begin); });
  return y;
}

struct FusedMish : torch::autograd::Function<FusedMish> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x_any) {
    const torch::Tensor x = x_any.contiguous();
    ctx->save_for_backward({x});
    return fused_forward(x);
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grads) {
    const torch::Tensor x = ctx->get_saved_variables()[0];
    const torch::Tensor grad_y = grads[0].contiguous();
    torch::Tensor grad_x = torch::empty_like(x);
    const float* in = x.data_ptr<float>();
    const float* g = grad_y.data_ptr<float>();
    float* out = grad_x.data_ptr<float>();
    at::parallel_for(0, x.numel(), kGrain, [&](int64_t begin, int64_t end) {
      mish_backward_kernel(in + begin, g + begin, out + begin, end - begin);
    });
    return {grad_x};
  }
};

}  // namespace

torch::Tensor mish(const torch::Tensor& x) {
  if (!x.device().is_cpu() || x.scalar_type() != torch::kFloat) return torch::mish(x);
  if (torch::GradMode::is_enabled() && x.requires_grad()) return FusedMish::apply(x);
  return fused_forward(x.contiguous());  // inference: no graph to record
}

}  // namespace lookat::policy
