// Data-parallel training over libtorch's c10d: the ranks meet at a TCP store
// served by rank 0, and gradients are summed by Gloo (on the CPU) in flat
// buckets. With one rank every call is a no-op, so the trainer has one path.
// Internal to policy.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <vector>

#include "policy/ranks.h"

namespace c10d {
class ProcessGroup;
}

namespace lookat::policy {

class DataParallel {
 public:
  explicit DataParallel(const Ranks& ranks);
  ~DataParallel();

  const Ranks& ranks() const { return ranks_; }
  bool leader() const { return ranks_.rank == 0; }

  /// \brief Every rank's tensors take rank 0's values (the initial weights).
  void broadcast(const std::vector<torch::Tensor>& tensors);
  /// \brief Each parameter's gradient becomes the sum over ranks of
  /// weight x its gradient; the weights are each rank's share of the global
  /// batch, so the result is the gradient of the global batch's mean loss.
  void reduce_gradients(const std::vector<torch::Tensor>& parameters, double weight);
  /// \brief The sum over ranks (the global batch's loss from the shares').
  double sum(double value);
  /// \brief Whether any rank says yes (a stop, a failed setup): all ranks agree.
  bool any(bool value);

 private:
  Ranks ranks_;
  c10::intrusive_ptr<c10d::ProcessGroup> group_;
};

}  // namespace lookat::policy
