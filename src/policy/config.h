// The diffusion policy's settings: presets in configs/policy/*.yaml (embedded
// in the binary), a YAML file of one's own, and key=value overrides. The key
// table in config.cpp is the one list of keys; unknown keys, wrong types and
// out-of-range values are errors that name the key.
#pragma once

#include <string>
#include <vector>

namespace lookat::policy {

struct PolicyConfig {
  std::string obs = "image";  ///< image | state
  int n_obs_steps = 2;
  int horizon = 16;
  int n_action_steps = 8;
  /// The policy's time step in control steps: its observations, its action
  /// chunk and its execution all run at kControlHz / frame_stride.
  int frame_stride = 1;
  std::vector<int> down_dims = {64, 128, 256};
  int kernel_size = 5;
  int n_groups = 8;
  int diffusion_step_embed_dim = 128;
  std::string encoder = "small";  ///< small | resnet18
  int image_feature_dim = 64;
  double crop_ratio = 0.9;
  int num_train_timesteps = 100;
  bool clip_sample = true;
  std::string inference = "ddim";  ///< ddim | ddpm
  int ddim_steps = 10;
  int batch_size = 64;
  double lr = 1e-4;
  double weight_decay = 1e-6;
  int warmup_steps = 200;
  int epochs = 60;
  int checkpoint_every = 10;
  double ema_power = 0.75;
  double ema_max_decay = 0.9999;
  int seed = 0;
  std::string device = "cpu";
  int threads = 2;
};

/// \brief Names of the embedded presets: cpu, paper, tiny.
std::vector<std::string> preset_names();
/// \brief A preset by name, or a YAML file when `name_or_path` ends in .yaml/.yml.
PolicyConfig load_config(const std::string& name_or_path);
/// \brief Parses YAML text (`where` names it in errors).
PolicyConfig parse_config(const std::string& yaml, const std::string& where);
/// \brief Applies "key=value" (the value in YAML syntax, e.g. down_dims=[32,64]).
void apply_override(PolicyConfig& config, const std::string& assignment);
/// \brief Throws std::invalid_argument naming the first bad value.
void validate(const PolicyConfig& config);
/// \brief The resolved configuration as YAML (what a run directory stores).
std::string to_yaml(const PolicyConfig& config);

}  // namespace lookat::policy
