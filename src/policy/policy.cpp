// The trained policy's inference (lookat eval): EMA weights from a run
// directory, observations in, unnormalised action chunks out.
#include <stdexcept>

#include "data/json_file.h"
#include "data/normalizer.h"
#include "policy/diffusion.h"
#include "policy/policy.h"
#include "policy/run_files.h"
#include "spaces/spaces.h"

namespace lookat::policy {
namespace fs = std::filesystem;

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
  s.config = parse_config(data::read_text_file(run_dir / "config.yaml"), (run_dir / "config.yaml").string());
  const nlohmann::json run = read_json(run_dir / "run.json");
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
  if (s.config.obs == ObsMode::image) images = torch::empty({B, n, s.shapes.image_height, s.shapes.image_width, 3}, torch::kUInt8);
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
      s.model->sample(images, states, s.config.inference == Inference::ddim, s.config.ddim_steps, std::move(generators));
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
