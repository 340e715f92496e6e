// lookat train: the training loop. The dataset's encoding is corpus.h, its
// windows and batches batches.h, the run directory's files run_files.h, and
// the trained policy's inference policy.cpp.
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "base/atomic_file.h"
#include "base/cpu.h"
#include "base/fnv1a.h"
#include "base/json_file.h"
#include "base/test_seam.h"
#include "data/normalizer.h"
#include "data/provenance.h"
#include "policy/adamw.h"
#include "policy/batches.h"
#include "policy/corpus.h"
#include "policy/data_parallel.h"
#include "policy/diffusion.h"
#include "policy/policy.h"
#include "policy/run_files.h"
#include "spaces/spaces.h"

namespace lookat::policy {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

torch::Tensor to_tensor(const Eigen::MatrixXd& m) {
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> f = m.cast<float>();
  return torch::from_blob(f.data(), {f.rows(), f.cols()}, torch::kFloat).clone();
}

torch::Tensor normalized_rows(const Eigen::MatrixXd& m, const data::Normalizer& n) {
  Eigen::MatrixXd out = m;
  for (long r = 0; r < m.rows(); ++r) out.row(r) = n.normalize(m.row(r).transpose()).transpose();
  return to_tensor(out);
}

double learning_rate(const PolicyConfig& c, long step, long total_steps) {
  if (step < c.warmup_steps) return c.lr * (step + 1) / c.warmup_steps;
  const double progress = static_cast<double>(step - c.warmup_steps) / std::max<long>(1, total_steps - c.warmup_steps);
  return c.lr * 0.5 * (1.0 + std::cos(M_PI * std::min(1.0, progress)));
}

// A resumed run must be the run it continues: same space, same settings.
void check_resumable(const TrainOptions& o) {
  if (!can_resume(o.out)) {
    throw std::runtime_error(o.out.string() + " has no checkpoint to resume from");
  }
  const nlohmann::json run = read_json(o.out / "run.json");
  if (run.value("space", "") != o.space->name) {
    throw std::runtime_error(o.out.string() + " was trained in space " + run.value("space", "?") + ", not " +
                             std::string(o.space->name));
  }
  const std::string frame = run.value("rotation_frame", std::string(spaces::rotation_frame_name(spaces::kUnrecordedRotationFrame)));
  if (frame != spaces::rotation_frame_name(o.rotation_frame) &&
      spaces::rotation_frame_matters(*o.space, robot::required(o.model, "lookat train"))) {
    throw std::runtime_error(o.out.string() + " was begun with " + std::string(o.space->name) + "'s rotations in the " +
                             frame + " frame, not in the " + std::string(spaces::rotation_frame_name(o.rotation_frame)) +
                             " frame asked for; resume it with --rotation-frame " + frame +
                             ", or train it again from its start (--force)");
  }
  // The thread count does not define a run: a run may resume on more or fewer cores.
  PolicyConfig stored = parse_config(base::read_text_file(o.out / "config.yaml"), (o.out / "config.yaml").string());
  stored.threads = o.config.threads;
  if (to_yaml(stored) != to_yaml(o.config)) {
    throw std::runtime_error(o.out.string() + " was trained with other settings (see its config.yaml); resume with "
                             "the same preset and overrides");
  }
}

// A run killed after logging an epoch but before its checkpoint redoes that
// epoch: keep only the complete lines of the epochs the checkpoint holds.
void keep_metrics_up_to(const fs::path& metrics, int epoch) {
  std::istringstream lines(fs::exists(metrics) ? base::read_text_file(metrics) : "");
  std::string kept;
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json m = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (m.is_object() && m.contains("epoch") && m["epoch"].is_number_integer() && m["epoch"].get<int>() <= epoch) {
      kept += line + "\n";
    }
  }
  base::write_file_atomically(metrics, kept, /*force=*/true);
}

}  // namespace

TrainResult train(const TrainOptions& o, const std::function<void(const EpochReport&)>& on_epoch,
                  const std::function<bool()>& stop, const std::function<void(long, long)>& on_step) {
  const PolicyConfig& config = o.config;
  const robot::RobotModel& robot_model = robot::required(o.model, "lookat train");
  validate(config);
  device_of(config);  // no CUDA here: say so before any work
  if (o.space == nullptr) throw std::invalid_argument("lookat train has no state-action space: set its space");
  const spaces::Space& space = *o.space;
  const fs::path latest = latest_checkpoint(o.out);
  // Written when a stop comes mid-epoch, removed once an epoch ends after it.
  const fs::path interrupted = interrupted_checkpoint(o.out);
  if (config.batch_size < o.ranks.world_size) {
    throw std::invalid_argument("batch_size " + std::to_string(config.batch_size) + " is smaller than the " +
                                std::to_string(o.ranks.world_size) + " ranks: each rank needs a share of the batch");
  }
  DataParallel ranks(o.ranks);
  // Rank 0 alone prepares the run directory; the others learn whether it could.
  {
    std::exception_ptr failed;
    if (ranks.leader()) {
      try {
        if (o.resume) {
          check_resumable(o);
        } else if (fs::exists(o.out) && !fs::is_empty(o.out)) {
          if (!o.force) throw std::runtime_error(o.out.string() + " already holds a run; pass --force to replace it or --resume to continue it");
          fs::remove_all(o.out);
        }
      } catch (...) {
        failed = std::current_exception();
      }
    }
    if (ranks.any(failed != nullptr)) {
      if (failed) std::rethrow_exception(failed);
      throw std::runtime_error("rank 0 could not prepare " + o.out.string() + " (its error says why)");
    }
  }

  configure_runtime(config.threads);
  torch::manual_seed(config.seed);  // the initial weights
  const Corpus corpus = load_corpus(o.data, space, config.obs, robot_model, o.rotation_frame);
  const std::string robot_hash = data::robot_model_hash(robot_model);
  data::require_same_robot(corpus.robot_model_hash, robot_model, o.data.string() + " was recorded with",
                           "train on data of this robot, or with the robot it was recorded with");
  const data::Normalizer state_norm = data::Normalizer::fit(corpus.states), action_norm = data::Normalizer::fit(corpus.actions);
  const torch::Tensor states_n = normalized_rows(corpus.states, state_norm);
  const torch::Tensor actions_n = normalized_rows(corpus.actions, action_norm);
  const std::vector<Window> windows = make_windows(corpus, config);
  const Shapes shapes{static_cast<int>(corpus.states.cols()), static_cast<int>(corpus.actions.cols()),
                      corpus.image_height, corpus.image_width};

  // Ranks on CUDA without a device index each take their machine's
  // LOCAL_RANK-th GPU (the run's settings keep "cuda").
  PolicyConfig placed = config;
  if (placed.device.cuda && placed.device.index < 0 && o.ranks.distributed()) placed.device.index = o.ranks.local_rank;
  DiffusionPolicy model(placed, shapes), ema(placed, shapes);
  torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(config.lr).weight_decay(config.weight_decay));
  {
    torch::NoGradGuard no_grad;
    auto src = model->parameters();
    auto dst = ema->parameters();
    for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
  }
  Ema averager(model, ema, config.ema_power, config.ema_max_decay);
  Checkpoint at;
  if (o.resume) {
    if (fs::exists(latest)) at = load_checkpoint(latest, model, &ema, &optimizer);
    if (fs::exists(interrupted)) {
      // Newer than latest.pt unless a crash came between an epoch's end and its removal.
      const Checkpoint mid = load_checkpoint(interrupted, model, &ema, &optimizer);
      if (mid.step > at.step || !fs::exists(latest)) {
        at = mid;
      } else {
        at = load_checkpoint(latest, model, &ema, &optimizer);
      }
    }
    if (ranks.leader()) keep_metrics_up_to(o.out / "metrics.jsonl", at.epoch);
  } else if (ranks.leader()) {
    fs::create_directories(o.out / "checkpoints");
    base::write_file_atomically(o.out / "config.yaml", to_yaml(config), true);
    const nlohmann::json run = {{"space", std::string(space.name)},
                                {"task", corpus.task},
                                // As given, and from the run's folder: no machine's absolute path.
                                {"dataset", o.data.string()},
                                {"dataset_from_run", fs::proximate(fs::absolute(o.data), fs::absolute(o.out)).string()},
                                {"dataset_fingerprint", base::Fnv1a::hex(corpus.fingerprint)},
                                {"fingerprint_version", kFingerprintVersion},
                                {"robot_model_hash", robot_hash},
                                {"rotation_frame", std::string(spaces::rotation_frame_name(o.rotation_frame))},
                                {"obs", to_string(config.obs)},
                                {"precision", to_string(resolved_precision(config))},
                                {"cpu", {{"model", base::this_cpu().model}, {"features", base::this_cpu().features}}},
                                {"camera", corpus.camera},
                                {"state_dim", shapes.state_dim},
                                {"action_dim", shapes.action_dim},
                                {"image_height", shapes.image_height},
                                {"image_width", shapes.image_width},
                                {"state_normalizer", nlohmann::json::parse(state_norm.to_json())},
                                {"action_normalizer", nlohmann::json::parse(action_norm.to_json())},
                                {"parameters", count_parameters(*model)},
                                {"train_seeds", corpus.seeds},
                                {"lookat_version", LOOKAT_VERSION},
                                {"commit", data::lookat_commit()}};
    base::write_file_atomically(o.out / "run.json", run.dump(2), true);
  }

  const long batch = config.batch_size;
  const long epoch_steps = steps_per_epoch(config, static_cast<long>(windows.size()));
  const long total_steps = epoch_steps * config.epochs;
  // Every rank starts from rank 0's weights (equal already when seeded alike;
  // this makes it so whatever the ranks' libtorch builds).
  ranks.broadcast(model->parameters());
  ranks.broadcast(ema->parameters());
  // Rank r trains on its share [share_begin, share_end) of every global batch.
  const long share_begin = batch * o.ranks.rank / o.ranks.world_size;
  const long share_end = batch * (o.ranks.rank + 1) / o.ranks.world_size;
  const double share_weight = static_cast<double>(share_end - share_begin) / batch;
  SampleStream stream(static_cast<long>(windows.size()), config.seed);
  TrainResult result;
  result.epochs_done = at.epoch;
  for (int epoch = at.epoch + 1; epoch <= config.epochs; ++epoch) {
    const auto t0 = Clock::now();
    // A run resumed mid-epoch continues the epoch's sums where they stopped.
    const long first_step = at.step - static_cast<long>(epoch - 1) * epoch_steps;
    double loss_sum = at.epoch_loss_sum;
    const double earlier_seconds = at.epoch_seconds;
    at.epoch_loss_sum = at.epoch_seconds = 0;
    model->train();
    for (long k = first_step; k < epoch_steps; ++k) {
      if (ranks.any(stop())) {  // all ranks stop at the same step
        if (ranks.leader() && k > 0) {  // keep the epoch's steps so far
          Checkpoint mid{epoch - 1, at.step, loss_sum,
                         earlier_seconds + std::chrono::duration<double>(Clock::now() - t0).count()};
          save_checkpoint(interrupted, model, ema, optimizer, mid);
        }
        result.mid_epoch = k > 0;
        result.interrupted = true;
        return result;
      }
      // Step s takes the stream's samples [s B, (s + 1) B): a resumed run
      // continues the same sequence, on any number of ranks.
      const Batch b = gather(corpus, states_n, actions_n, windows, stream, at.step * batch + share_begin,
                             share_end - share_begin, config);
      const double lr = learning_rate(config, at.step, total_steps);
      for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
      optimizer.zero_grad();
      const torch::Tensor loss = model->loss(b.images, b.states, b.actions, draw_training(config, shapes, b.keys));
      loss.backward();
      ranks.reduce_gradients(model->parameters(), share_weight);
      adamw_step(optimizer);
      ++at.step;
      averager.update(static_cast<int>(at.step));
      loss_sum += ranks.sum(loss.item<double>() * share_weight);
      if (on_step) on_step(at.step, total_steps);
      base::test_seam::kill_point("train-step");
    }
    at.epoch = epoch;
    const double seconds = earlier_seconds + std::chrono::duration<double>(Clock::now() - t0).count();
    const long samples = epoch_steps * batch;
    EpochReport report{epoch, config.epochs, loss_sum / epoch_steps, learning_rate(config, at.step - 1, total_steps),
                       samples / seconds, samples};
    if (ranks.leader()) {
      {
        std::ofstream metrics(o.out / "metrics.jsonl", std::ios::app);
        metrics << nlohmann::json{{"epoch", epoch}, {"loss", report.loss}, {"lr", report.lr}, {"step", at.step},
                                  {"samples_per_s", std::round(report.samples_per_s)}, {"epoch_s", seconds},
                                  {"ranks", o.ranks.world_size}}
                       .dump()
                << "\n";
      }
      if (epoch % config.checkpoint_every == 0 || epoch == config.epochs) {
        save_checkpoint(epoch_checkpoint(o.out, epoch), model, ema, optimizer, at);
      }
      save_checkpoint(latest, model, ema, optimizer, at);
      fs::remove(interrupted);
    }
    result.epochs_done = epoch;
    result.final_loss = report.loss;
    on_epoch(report);
  }
  return result;
}

}  // namespace lookat::policy
