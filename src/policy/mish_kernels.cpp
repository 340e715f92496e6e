// Compiled with -ffast-math -fopenmp-simd (CMakeLists.txt), which lets GCC
// call glibc's vector expf (libmvec), and once per instruction set
// (target_clones): the CPU picks its clone when the program loads.
//
// With e = exp(x), tanh(log(1 + e)) = n / (n + 2) where n = e (e + 2), so
// mish(x) = x n / (n + 2) takes one exp where libtorch 1.13's takes exp, log1p
// and tanh; and, with t = n / (n + 2) and sigmoid(x) = e / (1 + e),
// mish'(x) = t + x (1 - t^2) sigmoid(x), where 1 - t^2 is taken as
// 4 (n + 1) / (n + 2)^2: as a difference it would cancel for large x
// (fast-math's reciprocal leaves t a rounding short of 1).
#include "policy/mish_kernels.h"

#include <math.h>  // expf: the declaration glibc marks as having vector versions

namespace lookat::policy {
namespace {
// Above it t is 1 in float; below it exp cannot overflow. (A ternary, not
// std::min, which GCC does not vectorise.)
constexpr float kSaturation = 20.0f;
}  // namespace

__attribute__((target_clones("avx512f", "avx2", "default")))
void mish_forward_kernel(const float* x, float* y, int64_t n) {
#pragma omp simd
  for (int64_t i = 0; i < n; ++i) {
    const float e = expf(x[i] < kSaturation ? x[i] : kSaturation);
    const float m = e * (e + 2.0f);
    y[i] = x[i] * m / (m + 2.0f);
  }
}

__attribute__((target_clones("avx512f", "avx2", "default")))
void mish_backward_kernel(const float* x, const float* grad_y, float* grad_x, int64_t n) {
#pragma omp simd
  for (int64_t i = 0; i < n; ++i) {
    const float e = expf(x[i] < kSaturation ? x[i] : kSaturation);
    const float m = e * (e + 2.0f);
    const float r = 1.0f / (m + 2.0f);
    const float sigmoid = e / (1.0f + e);
    grad_x[i] = grad_y[i] * (m * r + x[i] * 4.0f * (m + 1.0f) * r * r * sigmoid);
  }
}

}  // namespace lookat::policy
