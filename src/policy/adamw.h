// One AdamW step in one pass over each parameter: libtorch 1.13's AdamW::step
// makes seven passes and a temporary per tensor (weight decay, two moment
// updates, sqrt, divide, add, addcdiv), a tenth of a CPU training step.
// Internal to policy.
#pragma once

#include <torch/torch.h>

namespace lookat::policy {

/// optimizer.step(), fused, for float CPU parameters: the same arithmetic as
/// libtorch's (decoupled weight decay, then the bias-corrected moments), on
/// the optimizer's own state, so checkpoints save and load as before.
/// Falls back to optimizer.step() for amsgrad or any other parameter (CUDA,
/// not float, not contiguous).
void adamw_step(torch::optim::AdamW& optimizer);

}  // namespace lookat::policy
