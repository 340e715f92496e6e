// Counts the floating-point operations of the convolutions and matrix
// products libtorch runs (forward and backward) from each op's input shapes,
// for bench policy's per-part GFLOP/s. libtorch 1.13's profiler counts
// neither conv1d (the U-Net's layer) nor convolution_backward.
// Internal to policy: only policy sources include libtorch.
#pragma once

#include <ATen/record_function.h>

#include <atomic>

namespace lookat::policy {

/// While one lives, every aten::convolution, aten::convolution_backward,
/// aten::mm, aten::addmm and aten::bmm on any thread adds its FLOPs (a
/// multiply-add counts 2); elementwise work (norms, activations, the
/// optimiser) is not counted. One at a time.
class FlopCounter {
 public:
  FlopCounter();
  ~FlopCounter();
  FlopCounter(const FlopCounter&) = delete;
  FlopCounter& operator=(const FlopCounter&) = delete;

  /// The FLOPs counted since the last take() (or since construction).
  double take();

 private:
  at::CallbackHandle handle_;
};

}  // namespace lookat::policy
