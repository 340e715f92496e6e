// The trained policy's inference (lookat eval): EMA weights from a run
// directory or an exported policy, observations in, unnormalised action
// chunks out; and the export that writes such a policy.
#include <unistd.h>

#include <charconv>
#include <stdexcept>
#include <string_view>

#include "base/atomic_file.h"
#include "base/fnv1a.h"
#include "base/json_file.h"
#include "data/normalizer.h"
#include "data/provenance.h"
#include "policy/clock.h"
#include "policy/corpus.h"
#include "policy/diffusion.h"
#include "policy/policy.h"
#include "policy/run_files.h"
#include "robot/mjcf.h"
#include "spaces/spaces.h"

namespace lookat::policy {
namespace fs = std::filesystem;

struct Policy::Impl {
  PolicyConfig config;
  const spaces::Space* space = nullptr;
  std::string task, camera;
  data::Normalizer state_norm, action_norm;
  Shapes shapes;
  DiffusionPolicy model{nullptr};
  int epoch = 0;
  std::vector<std::uint64_t> train_seeds;
  std::string robot_model_hash;
  spaces::RotationFrame rotation_frame = spaces::kUnrecordedRotationFrame;
  nlohmann::json about;  ///< run.json or policy.json: what the policy is and where it came from
};

void set_thread_count(int threads) { torch::set_num_threads(threads); }

namespace {

constexpr const char* kExportFormat = "lookat-policy";

constexpr int kFirstExportFormatVersion = 1;  // the weights' hash with the legacy FNV offset basis

std::uint64_t weights_hash(std::string_view bytes, int format_version) {
  base::Fnv1a hash(format_version == kFirstExportFormatVersion ? base::kLegacyFnv1aOffsetBasis
                                                                : base::kFnv1aOffsetBasis);
  hash.mix(bytes);
  return hash.value();
}

bool same_hash(const std::string& recorded_hex, std::uint64_t value) {  // format 1 wrote no leading zeros
  try {
    size_t used = 0;
    return std::stoull(recorded_hex, &used, 16) == value && used == recorded_hex.size();
  } catch (const std::logic_error&) {
    return false;
  }
}

// An exported policy's policy.json, checked before anything is built from it,
// and its weights' bytes (read once: checked here, loaded from memory).
nlohmann::json read_policy_json(const fs::path& dir, std::string& weights_bytes) {
  const fs::path file = dir / "policy.json";
  const std::string remedy = "export it again with lookat export";
  const nlohmann::json about = base::read_json_file(file, remedy);
  if (!about.is_object() || about.value("format", "") != kExportFormat) {
    throw std::runtime_error(file.string() + " is not a lookat policy (no \"format\": \"" + kExportFormat + "\"); " + remedy);
  }
  const int version = about.value("format_version", 0);
  if (version < kFirstExportFormatVersion || version > kExportFormatVersion) {
    throw std::runtime_error(file.string() + " has format version " + std::to_string(version) + "; this lookat reads " +
                             std::to_string(kExportFormatVersion) + ": use the lookat that exported it, or " + remedy);
  }
  const nlohmann::json& weights = about.at("weights");
  const fs::path weights_file = dir / weights.at("file").get<std::string>();
  weights_bytes = base::read_text_file(weights_file);
  if (static_cast<long>(weights_bytes.size()) != weights.at("bytes").get<long>() ||
      !same_hash(weights.at("fnv1a64").get<std::string>(), weights_hash(weights_bytes, version))) {
    throw std::runtime_error(weights_file.string() + " is damaged (its size or hash differs from policy.json's); " + remedy);
  }
  return about;
}

}  // namespace

bool is_exported_policy(const fs::path& dir) { return fs::exists(dir / "policy.json"); }

Policy::Policy(const fs::path& dir, const std::string& checkpoint) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  const bool exported = is_exported_policy(dir);
  if (!exported && !fs::exists(dir / "run.json")) {
    throw std::runtime_error(dir.string() + " is neither a run directory (run.json) nor an exported policy "
                             "(policy.json); make one with lookat train or lookat export");
  }
  s.config = parse_config(base::read_text_file(dir / "config.yaml"), (dir / "config.yaml").string());
  std::string weights;  // an exported policy's
  try {
    s.about = exported ? read_policy_json(dir, weights) : read_json(dir / "run.json");
    s.space = &spaces::by_name(s.about.at("space").get<std::string>());
    s.task = s.about.at("task");
    s.camera = s.about.value("camera", std::string(robot::mjcf::kEgoCamera));
    s.state_norm = data::Normalizer::from_json(s.about.at("state_normalizer").dump());
    s.action_norm = data::Normalizer::from_json(s.about.at("action_normalizer").dump());
    s.shapes = {s.about.at("state_dim"), s.about.at("action_dim"), s.about.at("image_height"), s.about.at("image_width")};
    if (s.about.contains("train_seeds")) s.train_seeds = s.about.at("train_seeds").get<std::vector<std::uint64_t>>();
    s.robot_model_hash = s.about.value("robot_model_hash", "");
    if (s.about.contains("rotation_frame")) s.rotation_frame = spaces::parse_rotation_frame(s.about.at("rotation_frame").get<std::string>());
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error((dir / (exported ? "policy.json" : "run.json")).string() + " lacks a field (" + e.what() +
                             "); " + (exported ? "export it again" : "train the run again"));
  }
  if (s.space->dim != s.shapes.action_dim) {
    throw std::runtime_error(dir.string() + ": action_dim " + std::to_string(s.shapes.action_dim) +
                             " does not match space " + std::string(s.space->name));
  }
  configure_runtime(s.config.threads);
  s.model = DiffusionPolicy(s.config, s.shapes);
  if (exported) {
    const int epoch = s.about.at("epoch");
    if (checkpoint != "latest" && checkpoint != std::to_string(epoch)) {
      throw std::invalid_argument(dir.string() + " is an exported policy of epoch " + std::to_string(epoch) +
                                  "; it holds no other checkpoint (leave --checkpoint out)");
    }
    s.epoch = load_weights(weights, (dir / s.about.at("weights").at("file").get<std::string>()).string(), s.model);
  } else {
    int epoch = 0;
    const bool numbered = std::from_chars(checkpoint.data(), checkpoint.data() + checkpoint.size(), epoch).ptr ==
                          checkpoint.data() + checkpoint.size();
    if (checkpoint != "latest" && (!numbered || epoch < 1)) {
      throw std::invalid_argument("checkpoint '" + checkpoint + "' is neither latest nor an epoch number");
    }
    const fs::path file = checkpoint == "latest" ? latest_checkpoint(dir) : epoch_checkpoint(dir, epoch);
    if (!fs::exists(file)) throw std::runtime_error("no checkpoint " + file.string());
    DiffusionPolicy trained(s.config, s.shapes);
    s.epoch = load_checkpoint(file, trained, &s.model, nullptr).epoch;
  }
  s.model->eval();
}

ExportResult export_policy(const fs::path& run_dir, const std::string& checkpoint, const fs::path& out, bool force) {
  if (is_exported_policy(run_dir)) {
    throw std::invalid_argument(run_dir.string() + " is already an exported policy; copy the folder instead");
  }
  base::refuse_to_overwrite(out, force, "replace it");
  Policy policy(run_dir, checkpoint);
  Policy::Impl& s = *policy.impl_;
  // Built beside its destination and moved in whole: a failed export leaves
  // whatever was at `out` before.
  const fs::path parent = fs::absolute(out).parent_path();
  fs::create_directories(parent);
  const fs::path staging = parent / ("." + out.filename().string() + ".export-" + std::to_string(::getpid()));
  fs::remove_all(staging);
  fs::create_directories(staging);
  try {
    const std::string bytes = save_weights(staging / "weights.pt", s.model, s.epoch);
    base::write_file_atomically(staging / "config.yaml", to_yaml(s.config), true);
    nlohmann::ordered_json about = {{"format", kExportFormat}, {"format_version", kExportFormatVersion}};
    for (const char* key : {"task", "space", "obs", "camera", "state_dim", "action_dim", "image_height", "image_width",
                            "state_normalizer", "action_normalizer", "parameters", "train_seeds", "dataset_fingerprint", "fingerprint_version", "robot_model_hash", "rotation_frame"}) {
      if (s.about.contains(key)) about[key] = s.about.at(key);
    }
    about["epoch"] = s.epoch;
    about["trained_at_commit"] = s.about.value("commit", "unknown");
    about["commit"] = data::lookat_commit();
    about["lookat_version"] = LOOKAT_VERSION;
    about["weights"] = {{"file", "weights.pt"}, {"bytes", static_cast<long>(bytes.size())}, {"fnv1a64", base::Fnv1a::hex(weights_hash(bytes, kExportFormatVersion))}};
    base::write_file_atomically(staging / "policy.json", about.dump(2) + "\n", true);
    const fs::path old = parent / ("." + out.filename().string() + ".old-" + std::to_string(::getpid()));
    if (fs::exists(out)) fs::rename(out, old);
    fs::rename(staging, out);
    fs::remove_all(old);
    return {s.epoch, static_cast<long>(bytes.size())};
  } catch (...) {
    fs::remove_all(staging);
    throw;
  }
}

Policy::~Policy() = default;
Policy::Policy(Policy&&) noexcept = default;
const PolicyConfig& Policy::config() const { return impl_->config; }
const spaces::Space& Policy::space() const { return *impl_->space; }
const std::string& Policy::task() const { return impl_->task; }
const std::string& Policy::camera() const { return impl_->camera; }
const std::vector<std::uint64_t>& Policy::train_seeds() const { return impl_->train_seeds; }
const std::string& Policy::robot_model_hash() const { return impl_->robot_model_hash; }
spaces::RotationFrame Policy::rotation_frame() const { return impl_->rotation_frame; }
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
        if (obs.rgb.size() != static_cast<size_t>(s.shapes.image_height * s.shapes.image_width * 3)) {
          throw std::invalid_argument("observation image has the wrong size");
        }
        images[b][k].copy_(torch::from_blob(const_cast<std::uint8_t*>(obs.rgb.data()),
                                            {s.shapes.image_height, s.shapes.image_width, 3}, torch::kUInt8));
      }
    }
  }
  std::vector<at::Generator> generators;
  for (std::uint64_t seed : noise_seeds) generators.push_back(at::detail::createCPUGenerator(seed));
  const torch::Tensor chunk = s.model->sample(images, states, std::move(generators));
  std::vector<std::vector<Eigen::VectorXd>> out(B);
  const torch::Tensor actions = chunk.to(torch::kDouble).contiguous();
  const PolicyClock clock(s.config);
  for (long b = 0; b < B; ++b) {
    for (int k = 0; k < clock.executed_actions(); ++k) {
      const torch::Tensor row = actions[b][clock.first_executed_action() + k].contiguous();
      Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(row.data_ptr<double>(), s.shapes.action_dim);
      out[b].push_back(s.action_norm.unnormalize(y));
    }
  }
  return out;
}

}  // namespace lookat::policy
