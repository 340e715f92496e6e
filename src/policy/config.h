// The diffusion policy's settings: presets in configs/policy/*.yaml (embedded
// in the binary), a YAML file of one's own, and key=value overrides. The key
// table in config.cpp is the one list of keys; unknown keys, wrong types and
// out-of-range values are errors that name the key.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "observation/mode.h"

namespace lookat::policy {

using observation::ObsMode;
using observation::through_camera;
enum class Encoder { small, flat, resnet18 };
enum class Inference { ddim, ddpm };
/// What the U-Net learns and how a chunk is drawn: diffusion (DDPM's noise
/// prediction, sampled by `inference`: DDIM or DDPM) or flow (flow matching:
/// the velocity from noise to the chunk along a straight path, integrated
/// from noise in flow_steps Euler steps).
enum class Head { diffusion, flow };
/// The arithmetic of the image encoder's convolutions on the CPU: fp32, bf16
/// (libtorch's CPU autocast: oneDNN's bf16 kernels, fast where the CPU has
/// AVX512_BF16 or AMX), or automatic: bf16 where the CPU has them, else fp32.
enum class Precision { fp32, bf16, automatic };
/// "cpu", "cuda" (the current CUDA device) or "cuda:N".
struct Device {
  bool cuda = false;
  int index = -1;
  bool operator==(const Device&) const = default;
};

std::string to_string(ObsMode mode);
std::string to_string(Encoder encoder);
std::string to_string(Inference inference);
std::string to_string(Head head);
std::string to_string(Precision precision);
std::string to_string(const Device& device);
/// \brief Parses a mode by name ("state" is read as privileged); throws
/// std::invalid_argument naming the choices.
using observation::parse_obs_mode;
/// \brief What a result's title says of its observation ("privileged state" for privileged).
std::string describe(ObsMode mode);

struct PolicyConfig {
  ObsMode obs = ObsMode::image;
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
  Encoder encoder = Encoder::small;
  int image_feature_dim = 64;
  double crop_ratio = 0.9;
  int num_train_timesteps = 100;
  bool clip_sample = true;
  Head head = Head::diffusion;
  Inference inference = Inference::ddim;  ///< the diffusion head's sampler
  int ddim_steps = 10;
  int flow_steps = 4;  ///< the flow head's Euler steps per chunk
  int batch_size = 64;
  double lr = 1e-4;
  double weight_decay = 1e-6;
  int warmup_steps = 200;
  int epochs = 60;
  /// Gradient steps in an epoch; 0: one pass over the windows. With a count,
  /// batches come from a stream of passes, each a fresh permutation, so that
  /// training is counted in gradient steps whatever the dataset's size.
  int steps_per_epoch = 0;
  int checkpoint_every = 10;
  double ema_power = 0.75;
  double ema_max_decay = 0.9999;
  int seed = 0;
  Device device;
  int threads = 2;
  Precision precision = Precision::automatic;
};

/// \brief What a configuration's precision comes to on this machine: fp32 or
/// bf16 (automatic: bf16 on a CPU with AVX512_BF16 or AMX-BF16; a CUDA device: fp32).
Precision resolved_precision(const PolicyConfig& config);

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
/// \brief Gradient steps in an epoch: steps_per_epoch, or one pass over `windows` training windows.
long steps_per_epoch(const PolicyConfig& config, long windows);
/// \brief The resolved configuration as YAML (what a run directory stores).
std::string to_yaml(const PolicyConfig& config);

/// A run directory's checkpoints: every checkpoint_every-th epoch's
/// (epoch_N.pt), the last finished epoch's (latest.pt), and, after a stop
/// mid-epoch, the epoch so far (interrupted.pt).
std::filesystem::path epoch_checkpoint(const std::filesystem::path& run_dir, int epoch);
std::filesystem::path latest_checkpoint(const std::filesystem::path& run_dir);
std::filesystem::path interrupted_checkpoint(const std::filesystem::path& run_dir);
/// \brief Whether `train --resume` has a checkpoint of the run to continue from.
bool can_resume(const std::filesystem::path& run_dir);

}  // namespace lookat::policy
