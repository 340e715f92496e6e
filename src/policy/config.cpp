#include "policy/config.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "base/cpu.h"
#include "policy/yaml_settings.h"
#include "policy/presets.h"  // generated: kPresets {name, yaml}

namespace lookat::policy {
namespace {

// The names of each setting that is one of a few choices; the first name of a
// value is the one written back.
template <typename E>
struct Choices;
template <>
struct Choices<ObsMode> {
  static constexpr const char* key = "obs";
  static constexpr const auto& list = observation::kObsModeNames;
};
template <>
struct Choices<Encoder> {
  static constexpr const char* key = "encoder";
  static constexpr std::pair<const char*, Encoder> list[] = {{"small", Encoder::small}, {"flat", Encoder::flat}, {"resnet18", Encoder::resnet18}};
};
template <>
struct Choices<Precision> {
  static constexpr const char* key = "precision";
  static constexpr std::pair<const char*, Precision> list[] = {
      {"fp32", Precision::fp32}, {"bf16", Precision::bf16}, {"auto", Precision::automatic}};
};
template <>
struct Choices<Head> {
  static constexpr const char* key = "head";
  static constexpr std::pair<const char*, Head> list[] = {{"diffusion", Head::diffusion}, {"flow", Head::flow}};
};
template <>
struct Choices<Inference> {
  static constexpr const char* key = "inference";
  static constexpr std::pair<const char*, Inference> list[] = {{"ddim", Inference::ddim}, {"ddpm", Inference::ddpm}};
};

template <typename E>
std::string name_of(E value) {
  for (const auto& [name, v] : Choices<E>::list) {
    if (v == value) return name;
  }
  throw std::logic_error(std::string("a ") + Choices<E>::key + " value without a name");
}

template <typename E>
E parse_choice(const std::string& text) {
  std::string names;
  for (const auto& [name, v] : Choices<E>::list) {
    if (text == name) return v;
    names += (names.empty() ? "" : " or ") + std::string(name);
  }
  throw std::invalid_argument(std::string(Choices<E>::key) + " must be " + names + ", got '" + text + "'");
}

Device parse_device(const std::string& text) {
  if (text == "cpu") return {};
  if (text == "cuda") return {true, -1};
  if (text.rfind("cuda:", 0) == 0 && text.size() > 5 && text.size() < 9 &&
      text.find_first_not_of("0123456789", 5) == std::string::npos) {
    return {true, std::stoi(text.substr(5))};
  }
  throw std::invalid_argument("device must be cpu, cuda or cuda:N, got '" + text + "'");
}

template <typename T>
constexpr bool is_choice = std::is_enum_v<std::remove_cv_t<T>> || std::is_same_v<std::remove_cv_t<T>, Device>;

template <typename T>
T parse_text(const std::string& text) {
  if constexpr (std::is_same_v<T, Device>) {
    return parse_device(text);
  } else {
    return parse_choice<T>(text);
  }
}

using Member = std::variant<int PolicyConfig::*, double PolicyConfig::*, bool PolicyConfig::*,
                            std::vector<int> PolicyConfig::*, ObsMode PolicyConfig::*, Encoder PolicyConfig::*,
                            Inference PolicyConfig::*, Head PolicyConfig::*, Device PolicyConfig::*,
                            Precision PolicyConfig::*>;

struct Key {
  const char* name;
  Member member;
};

// The one table of keys.
const std::vector<Key>& keys() {
  static const std::vector<Key> table = {
      {"obs", &PolicyConfig::obs},
      {"n_obs_steps", &PolicyConfig::n_obs_steps},
      {"horizon", &PolicyConfig::horizon},
      {"n_action_steps", &PolicyConfig::n_action_steps},
      {"frame_stride", &PolicyConfig::frame_stride},
      {"down_dims", &PolicyConfig::down_dims},
      {"kernel_size", &PolicyConfig::kernel_size},
      {"n_groups", &PolicyConfig::n_groups},
      {"diffusion_step_embed_dim", &PolicyConfig::diffusion_step_embed_dim},
      {"encoder", &PolicyConfig::encoder},
      {"image_feature_dim", &PolicyConfig::image_feature_dim},
      {"crop_ratio", &PolicyConfig::crop_ratio},
      {"num_train_timesteps", &PolicyConfig::num_train_timesteps},
      {"clip_sample", &PolicyConfig::clip_sample},
      {"head", &PolicyConfig::head},
      {"inference", &PolicyConfig::inference},
      {"ddim_steps", &PolicyConfig::ddim_steps},
      {"flow_steps", &PolicyConfig::flow_steps},
      {"batch_size", &PolicyConfig::batch_size},
      {"lr", &PolicyConfig::lr},
      {"weight_decay", &PolicyConfig::weight_decay},
      {"warmup_steps", &PolicyConfig::warmup_steps},
      {"epochs", &PolicyConfig::epochs},
      {"steps_per_epoch", &PolicyConfig::steps_per_epoch},
      {"checkpoint_every", &PolicyConfig::checkpoint_every},
      {"ema_power", &PolicyConfig::ema_power},
      {"ema_max_decay", &PolicyConfig::ema_max_decay},
      {"seed", &PolicyConfig::seed},
      {"device", &PolicyConfig::device},
      {"threads", &PolicyConfig::threads},
      {"precision", &PolicyConfig::precision},
  };
  return table;
}

std::string key_list() {
  std::string out;
  for (const Key& k : keys()) out += (out.empty() ? "" : ", ") + std::string(k.name);
  return out;
}

const Key& find_key(const std::string& name, const std::string& where) {
  for (const Key& k : keys()) {
    if (name == k.name) return k;
  }
  throw std::invalid_argument(where + ": unknown key '" + name + "'; known keys: " + key_list());
}

void set_value(PolicyConfig& c, const Key& key, const YAML::Node& node, const std::string& where) {
  const std::string at = where + ": '" + key.name + "'";
  try {
    std::visit(
        [&](auto member) {
          using T = std::remove_reference_t<decltype(c.*member)>;
          if constexpr (std::is_same_v<T, std::vector<int>>) {
            if (!node.IsSequence()) throw std::invalid_argument(at + " must be a list of integers, e.g. [64, 128]");
          } else if (!node.IsScalar()) {
            throw std::invalid_argument(at + " must be a single value");
          }
          if constexpr (is_choice<T>) {
            try {
              c.*member = parse_text<T>(node.as<std::string>());
            } catch (const std::invalid_argument& e) {
              throw std::invalid_argument(where + ": " + e.what());
            }
          } else {
            c.*member = node.as<T>();
          }
        },
        key.member);
  } catch (const YAML::BadConversion&) {
    const char* expected = std::visit(
        [](auto member) -> const char* {
          using T = std::remove_reference_t<decltype(PolicyConfig{}.*member)>;
          if constexpr (std::is_same_v<T, int>) return "an integer";
          if constexpr (std::is_same_v<T, double>) return "a number";
          if constexpr (std::is_same_v<T, bool>) return "true or false";
          if constexpr (is_choice<T>) return "a word";
          return "a list of integers";
        },
        key.member);
    throw std::invalid_argument(at + " must be " + expected + ", got '" + YAML::Dump(node) + "'");
  }
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

}  // namespace

std::string to_string(ObsMode mode) { return name_of(mode); }
std::string to_string(Encoder encoder) { return name_of(encoder); }
std::string to_string(Inference inference) { return name_of(inference); }
std::string to_string(Head head) { return name_of(head); }
std::string to_string(Precision precision) { return name_of(precision); }

Precision resolved_precision(const PolicyConfig& c) {
  if (c.precision != Precision::automatic) return c.precision;
  if (c.device.cuda) return Precision::fp32;
  return base::cpu_has("avx512_bf16") || base::cpu_has("amx_bf16") ? Precision::bf16 : Precision::fp32;
}
std::string to_string(const Device& d) {
  if (!d.cuda) return "cpu";
  return d.index < 0 ? "cuda" : "cuda:" + std::to_string(d.index);
}
std::string describe(ObsMode mode) { return mode == ObsMode::privileged ? "privileged state" : to_string(mode); }

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const auto& p : kPresets) names.emplace_back(p.name);
  return names;
}

PolicyConfig parse_config(const std::string& yaml, const std::string& where) {
  const YAML::Node root = parse_settings(yaml, where);
  PolicyConfig config;
  for (const auto& item : root) {
    set_value(config, find_key(item.first.as<std::string>(), where), item.second, where);
  }
  validate(config);
  return config;
}

PolicyConfig load_config(const std::string& name_or_path) {
  const std::filesystem::path path(name_or_path);
  if (path.extension() == ".yaml" || path.extension() == ".yml") {
    return parse_config(read_settings_file(name_or_path, "config"), name_or_path);
  }
  for (const auto& p : kPresets) {
    if (name_or_path == p.name) return parse_config(p.yaml, std::string("preset ") + p.name);
  }
  std::string names;
  for (const auto& n : preset_names()) names += (names.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown preset '" + name_or_path + "'; choose one of " + names +
                              " or give a .yaml file");
}

void apply_override(PolicyConfig& config, const std::string& assignment) {
  const Assignment a = parse_assignment(assignment);
  // On a bad value the configuration stays as it was.
  PolicyConfig changed = config;
  set_value(changed, find_key(a.key, "override"), a.value, a.where);
  validate(changed);
  config = changed;
}

void validate(const PolicyConfig& c) {
  require(c.n_obs_steps >= 1, "n_obs_steps must be at least 1");
  require(!(c.precision == Precision::bf16 && c.device.cuda), "precision bf16 is the CPU's; use fp32 or auto on CUDA");
  require(!c.down_dims.empty(), "down_dims must not be empty");
  require(c.n_groups >= 1, "n_groups must be at least 1");  // before it divides, below
  for (int d : c.down_dims) require(d > 0 && d % c.n_groups == 0, "each of down_dims must be a positive multiple of n_groups");
  const int stride = 1 << (c.down_dims.size() - 1);
  require(c.horizon >= 2 && c.horizon % stride == 0,
          "horizon must be a multiple of " + std::to_string(stride) + " (2 to the number of down_dims minus 1), got " +
              std::to_string(c.horizon));
  require(c.n_action_steps >= 1 && c.n_action_steps + c.n_obs_steps - 1 <= c.horizon,
          "n_action_steps must be at least 1 and n_obs_steps - 1 + n_action_steps at most horizon");
  require(c.frame_stride >= 1, "frame_stride must be at least 1");
  require(c.kernel_size >= 1 && c.kernel_size % 2 == 1, "kernel_size must be odd");
  require(c.diffusion_step_embed_dim >= 2 && c.diffusion_step_embed_dim % 2 == 0,
          "diffusion_step_embed_dim must be even and at least 2");
  require(c.image_feature_dim >= 1, "image_feature_dim must be at least 1");
  require(c.crop_ratio > 0.0 && c.crop_ratio <= 1.0, "crop_ratio must be in (0, 1]");
  require(c.num_train_timesteps >= 2, "num_train_timesteps must be at least 2");
  require(c.ddim_steps >= 1 && c.ddim_steps <= c.num_train_timesteps, "ddim_steps must be in [1, num_train_timesteps]");
  require(c.flow_steps >= 1 && c.flow_steps <= c.num_train_timesteps, "flow_steps must be in [1, num_train_timesteps]");
  require(c.batch_size >= 1, "batch_size must be at least 1");
  require(c.lr > 0.0, "lr must be positive");
  require(c.weight_decay >= 0.0, "weight_decay must not be negative");
  require(c.warmup_steps >= 0, "warmup_steps must not be negative");
  require(c.epochs >= 1, "epochs must be at least 1");
  require(c.steps_per_epoch >= 0, "steps_per_epoch must not be negative (0: one pass over the windows)");
  require(c.checkpoint_every >= 1, "checkpoint_every must be at least 1");
  require(c.ema_power > 0.0, "ema_power must be positive");
  require(c.ema_max_decay >= 0.0 && c.ema_max_decay < 1.0, "ema_max_decay must be in [0, 1)");
  require(c.seed >= 0, "seed must not be negative");
  require(c.threads >= 1, "threads must be at least 1");
}

long steps_per_epoch(const PolicyConfig& config, long windows) {
  if (config.steps_per_epoch > 0) return config.steps_per_epoch;
  return (windows + config.batch_size - 1) / config.batch_size;
}

std::filesystem::path epoch_checkpoint(const std::filesystem::path& run_dir, int epoch) {
  return run_dir / "checkpoints" / ("epoch_" + std::to_string(epoch) + ".pt");
}
std::filesystem::path latest_checkpoint(const std::filesystem::path& run_dir) { return run_dir / "checkpoints" / "latest.pt"; }
std::filesystem::path interrupted_checkpoint(const std::filesystem::path& run_dir) {
  return run_dir / "checkpoints" / "interrupted.pt";
}
bool can_resume(const std::filesystem::path& run_dir) {
  return std::filesystem::exists(latest_checkpoint(run_dir)) || std::filesystem::exists(interrupted_checkpoint(run_dir));
}

std::string to_yaml(const PolicyConfig& c) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const Key& k : keys()) {
    out << YAML::Key << k.name << YAML::Value;
    std::visit(
        [&](auto member) {
          using T = std::remove_reference_t<decltype(c.*member)>;
          if constexpr (std::is_same_v<T, std::vector<int>>) {
            out << YAML::Flow << c.*member;
          } else if constexpr (is_choice<T>) {
            out << to_string(c.*member);
          } else {
            out << c.*member;
          }
        },
        k.member);
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace lookat::policy
