#include "policy/run_files.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "base/atomic_file.h"
#include "base/json_file.h"

namespace lookat::policy {
namespace fs = std::filesystem;

nlohmann::json read_json(const fs::path& path) {
  return base::read_json_file(path, "restore it or train the run again");
}

namespace {

// Serialised in memory, then written atomically: libtorch's file writer
// terminates the program when a write fails (it throws from a destructor).
std::string write_archive(const fs::path& path, torch::serialize::OutputArchive& root, const std::string& on_failure) {
  std::ostringstream bytes;
  root.save_to(bytes);
  try {
    base::write_file_atomically(path, bytes.str(), /*force=*/true);
  } catch (const std::runtime_error& err) {
    throw std::runtime_error(std::string(err.what()) + on_failure);
  }
  return bytes.str();
}

}  // namespace

void save_checkpoint(const fs::path& path, DiffusionPolicy& model, DiffusionPolicy& ema,
                     torch::optim::AdamW& optimizer, const Checkpoint& at) {
  torch::serialize::OutputArchive root, m, e, o;
  model->save(m);
  ema->save(e);
  optimizer.save(o);
  root.write("model", m);
  root.write("ema", e);
  root.write("optimizer", o);
  root.write("epoch", torch::tensor(static_cast<int64_t>(at.epoch)));
  root.write("step", torch::tensor(static_cast<int64_t>(at.step)));
  root.write("epoch_loss_sum", torch::tensor(at.epoch_loss_sum, torch::kDouble));
  root.write("epoch_seconds", torch::tensor(at.epoch_seconds, torch::kDouble));
  write_archive(path, root, "; the checkpoints before it are kept");
}

std::string save_weights(const fs::path& path, DiffusionPolicy& ema, int epoch) {
  torch::serialize::OutputArchive root, e;
  ema->save(e);
  root.write("ema", e);
  root.write("epoch", torch::tensor(static_cast<int64_t>(epoch)));
  return write_archive(path, root, "");
}

int load_weights(const std::string& bytes, const std::string& name, DiffusionPolicy& model) {
  torch::serialize::InputArchive root, e;
  try {
    root.load_from(bytes.data(), bytes.size(), model->device);
    root.read("ema", e);
    model->load(e);
    torch::Tensor epoch;
    root.read("epoch", epoch);
    return static_cast<int>(epoch.item<int64_t>());
  } catch (const c10::Error& err) {
    throw std::runtime_error(name + " does not hold this policy's weights (" +
                             std::string(err.what_without_backtrace()).substr(0, 200) + ")");
  }
}

Checkpoint load_checkpoint(const fs::path& path, DiffusionPolicy& model, DiffusionPolicy* ema,
                           torch::optim::AdamW* optimizer) {
  torch::serialize::InputArchive root, m, e, o;
  try {
    root.load_from(path.string(), model->device);
    root.read("model", m);
    model->load(m);
    if (ema) {
      root.read("ema", e);
      (*ema)->load(e);
    }
    if (optimizer) {
      root.read("optimizer", o);
      optimizer->load(o);
    }
    torch::Tensor epoch, step, loss_sum, seconds;
    root.read("epoch", epoch);
    root.read("step", step);
    Checkpoint at{static_cast<int>(epoch.item<int64_t>()), step.item<int64_t>()};
    // Checkpoints written before mid-epoch stops have neither: they are at an epoch's end.
    if (root.try_read("epoch_loss_sum", loss_sum)) at.epoch_loss_sum = loss_sum.item<double>();
    if (root.try_read("epoch_seconds", seconds)) at.epoch_seconds = seconds.item<double>();
    return at;
  } catch (const c10::Error& err) {
    throw std::runtime_error(path.string() + " is not a checkpoint of this run's model (" +
                             std::string(err.what_without_backtrace()).substr(0, 200) + ")");
  }
}

}  // namespace lookat::policy
