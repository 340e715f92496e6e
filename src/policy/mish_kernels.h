// Mish, x tanh(softplus(x)) (Misra 2019), and its derivative on float arrays:
// the loops behind policy/mish.h, free of libtorch so that this one file can
// be compiled for vectorised exp (see mish_kernels.cpp).
#pragma once

#include <cstdint>

namespace lookat::policy {

/// y[i] = mish(x[i]) for i < n.
void mish_forward_kernel(const float* x, float* y, int64_t n);
/// grad_x[i] = grad_y[i] mish'(x[i]) for i < n.
void mish_backward_kernel(const float* x, const float* grad_y, float* grad_x, int64_t n);

}  // namespace lookat::policy
