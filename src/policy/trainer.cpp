// Training (lookat train) and acting (Policy) for the diffusion policy.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include "data/atomic_file.h"
#include "data/dataset.h"
#include "policy/diffusion.h"
#include "data/normalizer.h"
#include "policy/policy.h"
#include "spaces/spaces.h"

namespace lookat::policy {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

// The dataset in memory, encoded into the space: one row per recorded step.
struct Corpus {
  Eigen::MatrixXd states;   // (N, state_dim): robot state in the space [+ object state]
  Eigen::MatrixXd actions;  // (N, action_dim)
  torch::Tensor images;     // (N, H, W, 3) uint8, or undefined
  std::vector<std::pair<long, long>> episodes;  // [begin, end) rows
  std::uint64_t fingerprint = 1469598103934665603ULL;
  std::string task;
  int image_height = 0, image_width = 0;
  std::vector<std::uint64_t> seeds;  // of the demonstrations, so evaluation can avoid them
};

void mix(std::uint64_t& hash, double value) {  // FNV-1a over the bytes of the numbers
  const auto* bytes = reinterpret_cast<const unsigned char*>(&value);
  for (size_t i = 0; i < sizeof value; ++i) hash = (hash ^ bytes[i]) * 1099511628211ULL;
}

Corpus load_corpus(const fs::path& path, const spaces::Space& space, bool with_images, bool with_objects) {
  const data::DatasetReader reader(path);
  reader.check_finite();
  const data::DatasetInfo& info = reader.info();
  if (info.num_demos == 0) throw std::invalid_argument(path.string() + " has no demonstrations");
  if (with_images && info.image_width == 0) {
    throw std::invalid_argument(path.string() + " has no images; use obs=state or collect with images");
  }
  Corpus c;
  c.task = info.task;
  c.image_height = with_images ? info.image_height : 0;
  c.image_width = with_images ? info.image_width : 0;
  std::vector<Eigen::VectorXd> states, actions;
  std::vector<torch::Tensor> frames;
  for (int i = 0; i < info.num_demos; ++i) {
    const data::Episode e = reader.episode(i, with_images);
    c.seeds.push_back(e.seed);
    const long begin = static_cast<long>(states.size());
    for (int t = 0; t < e.length(); ++t) {
      Eigen::VectorXd s = spaces::encode(space, robot::default_model(), e.qpos[t]);
      if (with_objects) {
        Eigen::VectorXd full(s.size() + e.object[t].size());
        full << s, Eigen::Map<const Eigen::VectorXd>(e.object[t].data(), e.object[t].size());
        s = full;
      }
      states.push_back(s);
      actions.push_back(spaces::encode(space, robot::default_model(), e.actions[t]));
      for (int j = 0; j < robot::kConfigDim; ++j) {
        mix(c.fingerprint, e.qpos[t][j]);
        mix(c.fingerprint, e.actions[t][j]);
      }
    }
    if (with_images) {
      frames.push_back(torch::from_blob(const_cast<std::uint8_t*>(e.ego_rgb.data()),
                                        {e.length(), e.image_height, e.image_width, 3}, torch::kUInt8)
                           .clone());
    }
    c.episodes.emplace_back(begin, static_cast<long>(states.size()));
  }
  c.states.resize(states.size(), states[0].size());
  c.actions.resize(actions.size(), actions[0].size());
  for (size_t r = 0; r < states.size(); ++r) {
    c.states.row(r) = states[r].transpose();
    c.actions.row(r) = actions[r].transpose();
  }
  if (with_images) c.images = torch::cat(frames, 0);
  return c;
}

// Diffusion Policy's windows, on the policy's clock (every frame_stride-th
// control step): each covers `horizon` policy steps, its first n_obs_steps
// being the observations and all of them the action chunk. Windows start at
// every control step, from (n_obs - 1) policy steps before the episode to the
// last start whose executed actions (the n_action_steps after the
// observations) still begin inside it; steps outside the episode repeat its
// first or last frame.
struct Window {
  long episode_begin, episode_end, start;
};

std::vector<Window> make_windows(const Corpus& c, const PolicyConfig& config) {
  std::vector<Window> windows;
  const long stride = config.frame_stride;
  const long first = -(config.n_obs_steps - 1) * stride;
  for (const auto& [begin, end] : c.episodes) {
    const long last = (end - begin) - 1 - (config.horizon - config.n_action_steps) * stride;
    for (long start = first; start <= std::max(first, last); ++start) windows.push_back({begin, end, start});
  }
  return windows;
}

// The dataset row of the window's k-th policy step, `delay` control steps later.
long row_at(const Window& w, long k, const PolicyConfig& config, long delay = 0) {
  return std::clamp(w.episode_begin + w.start + k * config.frame_stride + delay, w.episode_begin, w.episode_end - 1);
}

torch::Tensor to_tensor(const Eigen::MatrixXd& m) {
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> f = m.cast<float>();
  return torch::from_blob(f.data(), {f.rows(), f.cols()}, torch::kFloat).clone();
}

struct Batch {
  torch::Tensor images, states, actions;
};

Batch gather(const Corpus& c, const torch::Tensor& states_n, const torch::Tensor& actions_n,
             const std::vector<Window>& windows, const std::vector<long>& order, size_t first, size_t count,
             const PolicyConfig& config) {
  std::vector<long> obs_rows, action_rows;
  for (size_t i = first; i < first + count; ++i) {
    const Window& w = windows[order[i]];
    for (int k = 0; k < config.n_obs_steps; ++k) obs_rows.push_back(row_at(w, k, config));
    // A recorded command is reached one control step later, and a policy
    // action is reached at the end of its frame_stride steps: action k is the
    // command recorded frame_stride - 1 steps after frame k, the one that
    // brings the robot to frame k + 1. (Frame k's own command would lag the
    // demonstration by frame_stride - 1 steps at every action.)
    for (int k = 0; k < config.horizon; ++k) action_rows.push_back(row_at(w, k, config, config.frame_stride - 1));
  }
  const torch::Tensor obs_index = torch::tensor(obs_rows, torch::kLong);
  const torch::Tensor action_index = torch::tensor(action_rows, torch::kLong);
  const long B = static_cast<long>(count);
  Batch b;
  b.states = states_n.index_select(0, obs_index).view({B, config.n_obs_steps, -1});
  b.actions = actions_n.index_select(0, action_index).view({B, config.horizon, -1});
  if (c.images.defined()) {
    b.images = c.images.index_select(0, obs_index).view({B, config.n_obs_steps, c.image_height, c.image_width, 3});
  }
  return b;
}

double learning_rate(const PolicyConfig& c, long step, long total_steps) {
  if (step < c.warmup_steps) return c.lr * (step + 1) / c.warmup_steps;
  const double progress = static_cast<double>(step - c.warmup_steps) / std::max<long>(1, total_steps - c.warmup_steps);
  return c.lr * 0.5 * (1.0 + std::cos(M_PI * std::min(1.0, progress)));
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Checkpoint {
  int epoch = 0;
  long step = 0;
};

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
  root.write("rng", at::detail::getDefaultCPUGenerator().get_state(), /*is_buffer=*/true);
  // Serialised in memory, then written atomically: libtorch's file writer
  // terminates the program when a write fails (it throws from a destructor).
  std::ostringstream bytes;
  root.save_to(bytes);
  try {
    data::write_file_atomically(path, bytes.str(), /*force=*/true);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string(e.what()) + "; the checkpoints before it are kept");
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
      torch::Tensor rng;
      root.read("rng", rng, /*is_buffer=*/true);
      at::Generator generator = at::detail::getDefaultCPUGenerator();
      generator.set_state(rng);
    }
    torch::Tensor epoch, step;
    root.read("epoch", epoch);
    root.read("step", step);
    return {static_cast<int>(epoch.item<int64_t>()), step.item<int64_t>()};
  } catch (const c10::Error& err) {
    throw std::runtime_error(path.string() + " is not a checkpoint of this run's model (" +
                             std::string(err.what_without_backtrace()).substr(0, 200) + ")");
  }
}

}  // namespace

TrainResult train(const TrainOptions& o, const std::function<void(const EpochReport&)>& on_epoch,
                  const std::function<bool()>& stop) {
  const PolicyConfig& config = o.config;
  validate(config);
  device_of(config);  // no CUDA here: say so before any work
  const spaces::Space& space = spaces::by_name(o.space);
  const bool image_mode = config.obs == "image";
  const fs::path latest = o.out / "checkpoints" / "latest.pt";
  if (o.resume) {
    if (!fs::exists(latest)) throw std::runtime_error(o.out.string() + " has no checkpoint to resume from");
    const nlohmann::json run = nlohmann::json::parse(read_text(o.out / "run.json"));
    if (run.at("space") != o.space) {
      throw std::runtime_error(o.out.string() + " was trained in space " + run.at("space").get<std::string>() +
                               ", not " + o.space);
    }
    // The thread count does not define a run: a run may resume on more or fewer cores.
    PolicyConfig stored = parse_config(read_text(o.out / "config.yaml"), (o.out / "config.yaml").string());
    stored.threads = config.threads;
    if (to_yaml(stored) != to_yaml(config)) {
      throw std::runtime_error(o.out.string() + " was trained with other settings (see its config.yaml); resume with the same preset and overrides");
    }
  } else if (fs::exists(o.out) && !fs::is_empty(o.out)) {
    if (!o.force) throw std::runtime_error(o.out.string() + " already holds a run; pass --force to replace it or --resume to continue it");
    fs::remove_all(o.out);
  }

  configure_runtime(config.threads);
  torch::manual_seed(config.seed);
  const Corpus corpus = load_corpus(o.data, space, image_mode, !image_mode);
  const data::Normalizer state_norm = data::Normalizer::fit(corpus.states), action_norm = data::Normalizer::fit(corpus.actions);
  const auto normalize_rows = [](const Eigen::MatrixXd& m, const data::Normalizer& n) {
    Eigen::MatrixXd out = m;
    for (long r = 0; r < m.rows(); ++r) out.row(r) = n.normalize(m.row(r).transpose()).transpose();
    return to_tensor(out);
  };
  const torch::Tensor states_n = normalize_rows(corpus.states, state_norm);
  const torch::Tensor actions_n = normalize_rows(corpus.actions, action_norm);
  const std::vector<Window> windows = make_windows(corpus, config);
  const Shapes shapes{static_cast<int>(corpus.states.cols()), static_cast<int>(corpus.actions.cols()),
                      corpus.image_height, corpus.image_width};

  DiffusionPolicy model(config, shapes), ema(config, shapes);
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
    at = load_checkpoint(latest, model, &ema, &optimizer);
    // A run killed after logging an epoch but before its checkpoint redoes that
    // epoch: keep only the complete lines of the epochs the checkpoint holds.
    std::istringstream lines(fs::exists(o.out / "metrics.jsonl") ? read_text(o.out / "metrics.jsonl") : "");
    std::string kept;
    for (std::string line; std::getline(lines, line);) {
      const nlohmann::json m = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
      if (m.is_object() && m.contains("epoch") && m["epoch"].is_number_integer() && m["epoch"].get<int>() <= at.epoch) {
        kept += line + "\n";
      }
    }
    data::write_file_atomically(o.out / "metrics.jsonl", kept, /*force=*/true);
  } else {
    fs::create_directories(o.out / "checkpoints");
    data::write_file_atomically(o.out / "config.yaml", to_yaml(config), true);
    std::ostringstream fingerprint;
    fingerprint << std::hex << corpus.fingerprint;
    const nlohmann::json run = {{"space", o.space},
                                {"task", corpus.task},
                                {"dataset", fs::absolute(o.data).string()},
                                {"dataset_fingerprint", fingerprint.str()},
                                {"obs", config.obs},
                                {"state_dim", shapes.state_dim},
                                {"action_dim", shapes.action_dim},
                                {"image_height", shapes.image_height},
                                {"image_width", shapes.image_width},
                                {"state_normalizer", nlohmann::json::parse(state_norm.to_json())},
                                {"action_normalizer", nlohmann::json::parse(action_norm.to_json())},
                                {"parameters", count_parameters(*model)},
                                {"train_seeds", corpus.seeds},
                                {"lookat_version", LOOKAT_VERSION}};
    data::write_file_atomically(o.out / "run.json", run.dump(2), true);
  }

  const long batches_per_epoch = (static_cast<long>(windows.size()) + config.batch_size - 1) / config.batch_size;
  const long total_steps = batches_per_epoch * config.epochs;
  TrainResult result;
  result.epochs_done = at.epoch;
  for (int epoch = at.epoch + 1; epoch <= config.epochs; ++epoch) {
    // The order of an epoch depends only on the seed and the epoch: a resumed run repeats it.
    std::vector<long> order(windows.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937_64(static_cast<std::uint64_t>(config.seed) * 1000003 + epoch));
    const auto t0 = Clock::now();
    double loss_sum = 0;
    long batches = 0;
    model->train();
    for (size_t first = 0; first < order.size(); first += config.batch_size) {
      if (stop()) {
        result.interrupted = true;
        return result;
      }
      const size_t count = std::min<size_t>(config.batch_size, order.size() - first);
      const Batch b = gather(corpus, states_n, actions_n, windows, order, first, count, config);
      const double lr = learning_rate(config, at.step, total_steps);
      for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
      optimizer.zero_grad();
      const torch::Tensor loss = model->loss(b.images, b.states, b.actions);
      loss.backward();
      optimizer.step();
      ++at.step;
      averager.update(static_cast<int>(at.step));
      loss_sum += loss.item<double>();
      ++batches;
    }
    at.epoch = epoch;
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    EpochReport report{epoch, config.epochs, loss_sum / batches, learning_rate(config, at.step - 1, total_steps),
                       windows.size() / seconds, static_cast<long>(windows.size())};
    {
      std::ofstream metrics(o.out / "metrics.jsonl", std::ios::app);
      metrics << nlohmann::json{{"epoch", epoch}, {"loss", report.loss}, {"lr", report.lr}, {"step", at.step},
                                {"samples_per_s", std::round(report.samples_per_s)}, {"epoch_s", seconds}}
                     .dump()
              << "\n";
    }
    if (epoch % config.checkpoint_every == 0 || epoch == config.epochs) {
      save_checkpoint(o.out / "checkpoints" / ("epoch_" + std::to_string(epoch) + ".pt"), model, ema, optimizer, at);
    }
    save_checkpoint(latest, model, ema, optimizer, at);
    result.epochs_done = epoch;
    result.final_loss = report.loss;
    on_epoch(report);
  }
  return result;
}

struct Policy::Impl {
  PolicyConfig config;
  std::string space, task;
  data::Normalizer state_norm, action_norm;
  Shapes shapes;
  DiffusionPolicy model{nullptr};
  int epoch = 0;
  std::vector<std::uint64_t> train_seeds;
};

Policy::Policy(const fs::path& run_dir, const std::string& checkpoint) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  if (!fs::exists(run_dir / "run.json")) {
    throw std::runtime_error(run_dir.string() + " is not a run directory (no run.json); make one with lookat train");
  }
  s.config = parse_config(read_text(run_dir / "config.yaml"), (run_dir / "config.yaml").string());
  const nlohmann::json run = nlohmann::json::parse(read_text(run_dir / "run.json"));
  s.space = run.at("space");
  s.task = run.at("task");
  s.state_norm = data::Normalizer::from_json(run.at("state_normalizer").dump());
  s.action_norm = data::Normalizer::from_json(run.at("action_normalizer").dump());
  s.shapes = {run.at("state_dim"), run.at("action_dim"), run.at("image_height"), run.at("image_width")};
  if (run.contains("train_seeds")) s.train_seeds = run.at("train_seeds").get<std::vector<std::uint64_t>>();
  if (spaces::by_name(s.space).dim != s.shapes.action_dim) {
    throw std::runtime_error(run_dir.string() + ": action_dim " + std::to_string(s.shapes.action_dim) +
                             " does not match space " + s.space);
  }
  configure_runtime(s.config.threads);
  s.model = DiffusionPolicy(s.config, s.shapes);
  const fs::path file = run_dir / "checkpoints" / (checkpoint == "latest" ? "latest.pt" : "epoch_" + checkpoint + ".pt");
  if (!fs::exists(file)) throw std::runtime_error("no checkpoint " + file.string());
  DiffusionPolicy trained(s.config, s.shapes);
  s.epoch = load_checkpoint(file, trained, &s.model, nullptr).epoch;
  s.model->eval();
}

Policy::~Policy() = default;
Policy::Policy(Policy&&) noexcept = default;
const PolicyConfig& Policy::config() const { return impl_->config; }
const std::string& Policy::space() const { return impl_->space; }
const std::string& Policy::task() const { return impl_->task; }
const std::vector<std::uint64_t>& Policy::train_seeds() const { return impl_->train_seeds; }
int Policy::state_dim() const { return impl_->shapes.state_dim; }
int Policy::image_width() const { return impl_->shapes.image_width; }
int Policy::image_height() const { return impl_->shapes.image_height; }
int Policy::epoch() const { return impl_->epoch; }

std::vector<std::vector<Eigen::VectorXd>> Policy::act(const std::vector<std::vector<Observation>>& histories,
                                                      const std::vector<std::uint64_t>& noise_seeds) {
  Impl& s = *impl_;
  if (!noise_seeds.empty() && noise_seeds.size() != histories.size()) {
    throw std::invalid_argument("act needs one noise seed per environment");
  }
  const long B = static_cast<long>(histories.size());
  const int n = s.config.n_obs_steps;
  torch::Tensor states = torch::empty({B, n, s.shapes.state_dim});
  torch::Tensor images;
  if (s.config.obs == "image") images = torch::empty({B, n, s.shapes.image_height, s.shapes.image_width, 3}, torch::kUInt8);
  for (long b = 0; b < B; ++b) {
    if (static_cast<int>(histories[b].size()) != n) {
      throw std::invalid_argument("act needs the last " + std::to_string(n) + " observations of each environment");
    }
    for (int k = 0; k < n; ++k) {
      const Observation& obs = histories[b][k];
      if (obs.state.size() != s.shapes.state_dim) throw std::invalid_argument("observation state has the wrong size");
      const Eigen::VectorXf x = s.state_norm.normalize(obs.state).cast<float>();
      states[b][k].copy_(torch::from_blob(const_cast<float*>(x.data()), {x.size()}, torch::kFloat));
      if (images.defined()) {
        if (obs.ego_rgb.size() != static_cast<size_t>(s.shapes.image_height * s.shapes.image_width * 3)) {
          throw std::invalid_argument("observation image has the wrong size");
        }
        images[b][k].copy_(torch::from_blob(const_cast<std::uint8_t*>(obs.ego_rgb.data()),
                                            {s.shapes.image_height, s.shapes.image_width, 3}, torch::kUInt8));
      }
    }
  }
  std::vector<at::Generator> generators;
  for (std::uint64_t seed : noise_seeds) generators.push_back(at::detail::createCPUGenerator(seed));
  const torch::Tensor chunk =
      s.model->sample(images, states, s.config.inference == "ddim", s.config.ddim_steps, std::move(generators));
  std::vector<std::vector<Eigen::VectorXd>> out(B);
  const torch::Tensor actions = chunk.to(torch::kDouble).contiguous();
  for (long b = 0; b < B; ++b) {
    for (int k = 0; k < s.config.n_action_steps; ++k) {
      const torch::Tensor row = actions[b][n - 1 + k].contiguous();
      Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(row.data_ptr<double>(), s.shapes.action_dim);
      out[b].push_back(s.action_norm.unnormalize(y));
    }
  }
  return out;
}

}  // namespace lookat::policy
