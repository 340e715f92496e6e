// The files of a run directory: config.yaml, run.json and the checkpoints.
// Internal to policy.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "policy/diffusion.h"

namespace lookat::policy {

/// \brief A JSON file; a damaged one is an error that names it.
nlohmann::json read_json(const std::filesystem::path& path);

/// Where training stands: epochs finished and gradient steps taken. A run
/// stopped mid-epoch (checkpoints/interrupted.pt) also keeps what the epoch in
/// progress has summed so far, so that its metrics line is the uninterrupted one's.
struct Checkpoint {
  int epoch = 0;
  long step = 0;
  double epoch_loss_sum = 0;  ///< the epoch in progress: its steps' losses, summed
  double epoch_seconds = 0;   ///< and the time they took
};

/// \brief Writes model, EMA and optimiser atomically (the previous file stays on failure).
void save_checkpoint(const std::filesystem::path& path, DiffusionPolicy& model, DiffusionPolicy& ema,
                     torch::optim::AdamW& optimizer, const Checkpoint& at);
/// \brief Reads what is asked for (ema and optimizer may be null); throws
/// naming the file when it does not fit the model.
Checkpoint load_checkpoint(const std::filesystem::path& path, DiffusionPolicy& model, DiffusionPolicy* ema,
                           torch::optim::AdamW* optimizer);

/// \brief An exported policy's weights: the EMA model and its epoch, nothing
/// to train on. Returns the bytes written, so that policy.json can hash them.
std::string save_weights(const std::filesystem::path& path, DiffusionPolicy& ema, int epoch);
/// \brief Loads the bytes of a file written by save_weights (`name` for
/// errors); returns the epoch.
int load_weights(const std::string& bytes, const std::string& name, DiffusionPolicy& model);

}  // namespace lookat::policy
