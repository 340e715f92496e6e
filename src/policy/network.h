// The diffusion policy's networks (Chi et al. 2023, the paper's §III-C):
// a 1-D conditional U-Net over the action chunk with FiLM conditioning on the
// diffusion step and the observation features, and two image encoders.
// Internal to policy: only policy sources include libtorch.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "policy/config.h"

namespace lookat::policy {

/// Sinusoidal embedding of the diffusion step (a batch of integers).
torch::Tensor sinusoidal_embedding(const torch::Tensor& steps, int dim);

/// Conv1d -> GroupNorm -> Mish.
struct Conv1dBlockImpl : torch::nn::Module {
  Conv1dBlockImpl(int in, int out, int kernel, int groups);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv1d conv{nullptr};
  torch::nn::GroupNorm norm{nullptr};
};
TORCH_MODULE(Conv1dBlock);

/// Two Conv1d blocks with FiLM (per-channel scale and bias from the condition)
/// between them, and a residual connection.
struct ConditionalResidualBlockImpl : torch::nn::Module {
  ConditionalResidualBlockImpl(int in, int out, int cond_dim, int kernel, int groups);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& cond);
  Conv1dBlock block0{nullptr}, block1{nullptr};
  torch::nn::Linear film{nullptr};
  torch::nn::Conv1d residual{nullptr};  // 1x1 when the widths differ
  int out_channels;
};
TORCH_MODULE(ConditionalResidualBlock);

/// The U-Net: input (B, horizon, action_dim), output the predicted noise.
struct ConditionalUnet1dImpl : torch::nn::Module {
  ConditionalUnet1dImpl(int action_dim, int global_cond_dim, const PolicyConfig& config);
  torch::Tensor forward(const torch::Tensor& sample, const torch::Tensor& steps, const torch::Tensor& global_cond);

  int step_embed_dim;
  torch::nn::Sequential step_encoder{nullptr};
  std::vector<std::pair<ConditionalResidualBlock, ConditionalResidualBlock>> down_blocks, up_blocks;
  std::vector<torch::nn::Conv1d> downsample;
  std::vector<torch::nn::ConvTranspose1d> upsample;
  ConditionalResidualBlock mid0{nullptr}, mid1{nullptr};
  Conv1dBlock final_block{nullptr};
  torch::nn::Conv1d final_conv{nullptr};
};
TORCH_MODULE(ConditionalUnet1d);

/// Image encoder: (B, 3, H, W) float in [0, 1] -> (B, feature_dim).
/// "small" (CPU): three ReLU convolutions (8x8 stride 4, 4x4 stride 2, 3x3:
/// 32, 64, 64 channels), a spatial softmax that gives each channel's expected
/// image position (64 keypoints), and a linear head. No normalisation layers:
/// GroupNorm and Mish on large feature maps cost most of a CPU training step.
/// "flat": the same convolutions, their feature map flattened into the linear
/// head (as DQN's encoder), so that the head reads where as well as what.
/// "resnet18": ResNet-18 with GroupNorm in place of BatchNorm, average pooled (512).
struct ImageEncoderImpl : torch::nn::Module {
  /// height, width: the images it will see (the crops).
  ImageEncoderImpl(const PolicyConfig& config, int height, int width);
  torch::Tensor forward(const torch::Tensor& images);
  int feature_dim;
  torch::nn::Sequential body{nullptr};
  torch::nn::Linear head{nullptr};
  bool keypoints = false;  ///< spatial softmax after the body
  /// The body's convolutions in bf16 (CPU autocast; resolved_precision), the
  /// head in fp32. Only the small and flat bodies (convolutions and ReLUs):
  /// libtorch 1.13's CPU autocast cannot mix GroupNorm (resnet18) with bf16.
  bool bf16 = false;
};
TORCH_MODULE(ImageEncoder);

/// Expected (x, y) in [-1, 1] of each channel's softmax over the image:
/// (B, C, H, W) -> (B, 2 C).
torch::Tensor spatial_softmax(const torch::Tensor& features);

/// The side of a crop: crop_ratio of `extent`, rounded, at least 1.
int64_t crop_extent(int64_t extent, double crop_ratio);

/// Crops a batch of uint8 (B, H, W, 3) images to crop_ratio of their size,
/// at the given (B, 2) offsets (top, left) or, when undefined, in the centre,
/// as float (B, 3, h, w) in [0, 1].
torch::Tensor crop_images(const torch::Tensor& images_uint8, double crop_ratio, const torch::Tensor& offsets);

/// Parameters that training updates.
long count_parameters(torch::nn::Module& module);

}  // namespace lookat::policy
