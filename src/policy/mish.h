// Mish as the policy's networks use it: one pass over the tensor forward and
// one backward (mish_kernels.h), where libtorch 1.13's mish and mish_backward
// took a fifth of the U-Net's training step on a CPU (docs/benchmarks.md).
// Internal to policy.
#pragma once

#include <torch/torch.h>

namespace lookat::policy {

/// mish(x) = x tanh(softplus(x)), differentiable. Call it policy::mish: at::mish is found too. A float CPU tensor takes
/// the fused kernels; any other tensor (CUDA, bf16, double) torch::mish.
torch::Tensor mish(const torch::Tensor& x);

}  // namespace lookat::policy
