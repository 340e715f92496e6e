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

/// The U-Net's stride-1 convolutions ('same' padding, kernel / 2 a side) run
/// as one GEMM over the unfolded windows on the CPU in two cases:
/// - a batch of one (a chunk's inference), where libtorch does not call
///   oneDNN but its own im2col convolution (`slow_conv2d`), slower than one
///   GEMM over the same windows (on AVX2 and on AVX-512 CPUs alike);
/// - on a CPU without AVX-512, sequences of at most kGemmConv1dMaxLength
///   steps in batches of at least kGemmConv1dMinRows windows: at 4 steps (the
///   deepest level of a 16-step horizon) and batch 64, oneDNN's convolution
///   forward and backward took 1.4-2x the GEMM's time (AMD EPYC, AVX2,
///   128-512 channels); at 8 and 16 steps oneDNN was as fast or faster. With
///   AVX-512 oneDNN is the faster at every training shape: 256 -> 256 at 4
///   steps took 2.6 ms against the GEMM's 7.7 ms (AMD EPYC with AVX-512,
///   2026-12-21, python3-torch, 2 threads; OpenBLAS runs its Haswell kernels).
/// The weights are the nn::Conv1d's, so checkpoints and exports are
/// unchanged; results agree to float rounding.
constexpr int64_t kGemmConv1dMaxLength = 4;
constexpr int64_t kGemmConv1dMinRows = 64;

/// \brief Whether same_conv1d takes the GEMM for x (B, in, L) on this machine's CPU.
bool conv1d_takes_gemm(const torch::Tensor& x);
/// `conv` (stride 1, padding kernel / 2) applied to x (B, in, L) as one GEMM over the unfolded windows.
torch::Tensor gemm_conv1d(torch::nn::Conv1dImpl& conv, const torch::Tensor& x);
/// `conv` applied to x: gemm_conv1d where conv1d_takes_gemm, else oneDNN's convolution.
torch::Tensor same_conv1d(torch::nn::Conv1dImpl& conv, const torch::Tensor& x);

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
  /// mish_cond: Mish of the condition, which every block of a U-Net shares.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mish_cond);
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
