#include "policy/network.h"

#include <ATen/autocast_mode.h>

#include <cmath>

#include "base/cpu.h"
#include "policy/mish.h"

namespace lookat::policy {
namespace nn = torch::nn;

torch::Tensor sinusoidal_embedding(const torch::Tensor& steps, int dim) {
  const int half = dim / 2;
  const double scale = std::log(10000.0) / (half - 1);
  const torch::Tensor freqs = torch::exp(torch::arange(half, steps.options().dtype(torch::kFloat)) * -scale);
  const torch::Tensor angles = steps.to(torch::kFloat).unsqueeze(1) * freqs.unsqueeze(0);
  return torch::cat({angles.sin(), angles.cos()}, 1);
}

bool conv1d_takes_gemm(const torch::Tensor& x) {
  static const bool short_sequences_pay = !base::cpu_has("avx512f");  // see kGemmConv1dMaxLength
  const int64_t length = x.size(2);
  const bool training_batch = length <= kGemmConv1dMaxLength && x.size(0) * length >= kGemmConv1dMinRows;
  return x.device().is_cpu() && (x.size(0) == 1 || (training_batch && short_sequences_pay));
}

torch::Tensor same_conv1d(nn::Conv1dImpl& conv, const torch::Tensor& x) {
  return conv1d_takes_gemm(x) ? gemm_conv1d(conv, x) : conv.forward(x);
}

torch::Tensor gemm_conv1d(nn::Conv1dImpl& conv, const torch::Tensor& x) {
  const int64_t length = x.size(2);
  const torch::Tensor& w = conv.weight;  // (out, in, kernel)
  const int64_t B = x.size(0), in = x.size(1), out = w.size(0), kernel = w.size(2), pad = kernel / 2;
  // Each output step's window of `kernel` input steps as one row: (B L, in kernel).
  const torch::Tensor padded = pad > 0 ? torch::constant_pad_nd(x, {pad, pad}) : x;
  const torch::Tensor windows = padded.unfold(2, kernel, 1).permute({0, 2, 1, 3}).reshape({B * length, in * kernel});
  const torch::Tensor w_rows = w.reshape({out, in * kernel}).t();
  const torch::Tensor y = conv.bias.defined() ? torch::addmm(conv.bias, windows, w_rows) : torch::mm(windows, w_rows);
  return y.view({B, length, out}).permute({0, 2, 1});
}

Conv1dBlockImpl::Conv1dBlockImpl(int in, int out, int kernel, int groups)
    : conv(register_module("conv", nn::Conv1d(nn::Conv1dOptions(in, out, kernel).padding(kernel / 2)))),
      norm(register_module("norm", nn::GroupNorm(groups, out))) {}

torch::Tensor Conv1dBlockImpl::forward(const torch::Tensor& x) { return policy::mish(norm(same_conv1d(*conv, x))); }

ConditionalResidualBlockImpl::ConditionalResidualBlockImpl(int in, int out, int cond_dim, int kernel, int groups)
    : block0(register_module("block0", Conv1dBlock(in, out, kernel, groups))),
      block1(register_module("block1", Conv1dBlock(out, out, kernel, groups))),
      film(register_module("film", nn::Linear(cond_dim, 2 * out))),
      out_channels(out) {
  if (in != out) residual = register_module("residual", nn::Conv1d(nn::Conv1dOptions(in, out, 1)));
}

torch::Tensor ConditionalResidualBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& mish_cond) {
  torch::Tensor h = block0(x);
  // FiLM: scale and bias per channel from Mish(cond).
  const torch::Tensor film_out = film(mish_cond).view({-1, 2, out_channels, 1});
  h = film_out.select(1, 0) * h + film_out.select(1, 1);
  h = block1(h);
  return h + (residual ? same_conv1d(*residual, x) : x);
}

ConditionalUnet1dImpl::ConditionalUnet1dImpl(int action_dim, int global_cond_dim, const PolicyConfig& c)
    : step_embed_dim(c.diffusion_step_embed_dim) {
  const int dsed = c.diffusion_step_embed_dim;
  step_encoder = register_module(
      "step_encoder", nn::Sequential(nn::Linear(dsed, 4 * dsed), nn::Functional(policy::mish), nn::Linear(4 * dsed, dsed)));
  const int cond_dim = dsed + global_cond_dim;
  std::vector<int> dims = {action_dim};
  dims.insert(dims.end(), c.down_dims.begin(), c.down_dims.end());
  const int levels = static_cast<int>(c.down_dims.size());
  for (int i = 0; i < levels; ++i) {
    const std::string name = "down" + std::to_string(i);
    down_blocks.emplace_back(
        register_module(name + "_a", ConditionalResidualBlock(dims[i], dims[i + 1], cond_dim, c.kernel_size, c.n_groups)),
        register_module(name + "_b",
                        ConditionalResidualBlock(dims[i + 1], dims[i + 1], cond_dim, c.kernel_size, c.n_groups)));
    if (i < levels - 1) {
      downsample.push_back(register_module(
          name + "_downsample", nn::Conv1d(nn::Conv1dOptions(dims[i + 1], dims[i + 1], 3).stride(2).padding(1))));
    }
  }
  const int mid = dims.back();
  mid0 = register_module("mid0", ConditionalResidualBlock(mid, mid, cond_dim, c.kernel_size, c.n_groups));
  mid1 = register_module("mid1", ConditionalResidualBlock(mid, mid, cond_dim, c.kernel_size, c.n_groups));
  // Up: from the deepest level back to the first, each taking the skip connection.
  for (int i = levels - 1; i >= 1; --i) {
    const std::string name = "up" + std::to_string(i);
    const int in = dims[i + 1], out = dims[i];
    up_blocks.emplace_back(
        register_module(name + "_a", ConditionalResidualBlock(2 * in, out, cond_dim, c.kernel_size, c.n_groups)),
        register_module(name + "_b", ConditionalResidualBlock(out, out, cond_dim, c.kernel_size, c.n_groups)));
    upsample.push_back(register_module(
        name + "_upsample", nn::ConvTranspose1d(nn::ConvTranspose1dOptions(out, out, 4).stride(2).padding(1))));
  }
  final_block = register_module("final_block", Conv1dBlock(dims[1], dims[1], c.kernel_size, c.n_groups));
  final_conv = register_module("final_conv", nn::Conv1d(nn::Conv1dOptions(dims[1], action_dim, 1)));
}

torch::Tensor ConditionalUnet1dImpl::forward(const torch::Tensor& sample, const torch::Tensor& steps,
                                             const torch::Tensor& global_cond) {
  torch::Tensor x = sample.transpose(1, 2);  // (B, action_dim, horizon)
  const torch::Tensor cond = torch::cat({step_encoder->forward(sinusoidal_embedding(steps, step_embed_dim)), global_cond}, 1);
  // Every block's FiLM reads Mish(cond): computed once, not once a block.
  const torch::Tensor mish_cond = policy::mish(cond);
  std::vector<torch::Tensor> skips;
  for (size_t i = 0; i < down_blocks.size(); ++i) {
    x = down_blocks[i].second(down_blocks[i].first(x, mish_cond), mish_cond);
    skips.push_back(x);
    if (i < downsample.size()) x = downsample[i](x);
  }
  x = mid1(mid0(x, mish_cond), mish_cond);
  for (size_t i = 0; i < up_blocks.size(); ++i) {
    x = torch::cat({x, skips[skips.size() - 1 - i]}, 1);
    x = up_blocks[i].second(up_blocks[i].first(x, mish_cond), mish_cond);
    x = upsample[i](x);
  }
  x = final_conv(final_block(x));
  return x.transpose(1, 2);
}

namespace {

// ResNet-18 basic block with GroupNorm (channels / 16 groups, as Chi et al.).
struct BasicBlockImpl : nn::Module {
  BasicBlockImpl(int in, int out, int stride) {
    conv1 = register_module("conv1", nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)));
    norm1 = register_module("norm1", nn::GroupNorm(out / 16, out));
    conv2 = register_module("conv2", nn::Conv2d(nn::Conv2dOptions(out, out, 3).padding(1).bias(false)));
    norm2 = register_module("norm2", nn::GroupNorm(out / 16, out));
    if (stride != 1 || in != out) {
      down = register_module("down", nn::Sequential(nn::Conv2d(nn::Conv2dOptions(in, out, 1).stride(stride).bias(false)),
                                                    nn::GroupNorm(out / 16, out)));
    }
  }
  torch::Tensor forward(const torch::Tensor& x) {
    const torch::Tensor h = norm2(conv2(torch::relu(norm1(conv1(x)))));
    return torch::relu(h + (down ? down->forward(x) : x));
  }
  nn::Conv2d conv1{nullptr}, conv2{nullptr};
  nn::GroupNorm norm1{nullptr}, norm2{nullptr};
  nn::Sequential down{nullptr};
};
TORCH_MODULE(BasicBlock);

nn::Sequential resnet18_group_norm() {
  nn::Sequential s(nn::Conv2d(nn::Conv2dOptions(3, 64, 7).stride(2).padding(3).bias(false)), nn::GroupNorm(4, 64),
                   nn::ReLU(), nn::MaxPool2d(nn::MaxPool2dOptions(3).stride(2).padding(1)));
  int in = 64;
  for (int width : {64, 128, 256, 512}) {
    s->push_back(BasicBlock(in, width, width == 64 ? 1 : 2));
    s->push_back(BasicBlock(width, width, 1));
    in = width;
  }
  s->push_back(nn::AdaptiveAvgPool2d(nn::AdaptiveAvgPool2dOptions(1)));
  s->push_back(nn::Flatten());
  return s;
}

nn::Sequential small_convnet() {
  nn::Sequential s;
  int in = 3;
  for (auto [width, kernel, stride] : {std::tuple{32, 8, 4}, std::tuple{64, 4, 2}, std::tuple{64, 3, 1}}) {
    s->push_back(nn::Conv2d(nn::Conv2dOptions(in, width, kernel).stride(stride).padding(kernel / 2 - (stride > 2))));
    s->push_back(nn::ReLU());
    in = width;
  }
  return s;
}

constexpr int kSmallKeypoints = 64;

}  // namespace

ImageEncoderImpl::ImageEncoderImpl(const PolicyConfig& c, int height, int width)
    : bf16(resolved_precision(c) == Precision::bf16 && c.encoder != Encoder::resnet18 && !c.device.cuda) {
  if (c.encoder == Encoder::resnet18) {
    body = register_module("body", resnet18_group_norm());
    feature_dim = 512;
    return;
  }
  body = register_module("body", small_convnet());
  feature_dim = c.image_feature_dim;
  keypoints = c.encoder == Encoder::small;
  long inputs = 2 * kSmallKeypoints;
  if (!keypoints) {
    torch::NoGradGuard no_grad;
    inputs = body->forward(torch::zeros({1, 3, height, width})).numel();
  }
  head = register_module("head", nn::Linear(inputs, c.image_feature_dim));
}

namespace {

// libtorch's CPU autocast to bf16 while it lives (thread-local, as Python's torch.autocast).
class CpuAutocast {
 public:
  explicit CpuAutocast(bool on) : on_(on) {
    if (!on_) return;
    was_enabled_ = at::autocast::is_cpu_enabled();
    was_dtype_ = at::autocast::get_autocast_cpu_dtype();
    at::autocast::set_cpu_enabled(true);
    at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
    at::autocast::increment_nesting();
  }
  ~CpuAutocast() {
    if (!on_) return;
    if (at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
    at::autocast::set_cpu_enabled(was_enabled_);
    at::autocast::set_autocast_cpu_dtype(was_dtype_);
  }
  CpuAutocast(const CpuAutocast&) = delete;
  CpuAutocast& operator=(const CpuAutocast&) = delete;

 private:
  bool on_, was_enabled_ = false;
  at::ScalarType was_dtype_ = at::kBFloat16;
};

}  // namespace

torch::Tensor ImageEncoderImpl::forward(const torch::Tensor& images) {
  torch::Tensor features;
  {
    const CpuAutocast autocast(bf16 && images.device().is_cpu());
    features = body->forward(images);
  }
  features = features.to(torch::kFloat);
  features = keypoints ? spatial_softmax(features) : features.flatten(1);
  return head ? head(features) : features;
}

torch::Tensor spatial_softmax(const torch::Tensor& features) {
  const int64_t B = features.size(0), C = features.size(1), H = features.size(2), W = features.size(3);
  const torch::Tensor weights = torch::softmax(features.reshape({B, C, H * W}), 2).view({B, C, H, W});
  const auto options = features.options();
  const torch::Tensor ys = torch::linspace(-1, 1, H, options), xs = torch::linspace(-1, 1, W, options);
  const torch::Tensor x = (weights.sum(2) * xs).sum(2), y = (weights.sum(3) * ys).sum(2);  // (B, C)
  return torch::cat({x, y}, 1);
}

int64_t crop_extent(int64_t extent, double crop_ratio) { return std::max<int64_t>(1, std::lround(extent * crop_ratio)); }

torch::Tensor crop_images(const torch::Tensor& images_uint8, double crop_ratio, const torch::Tensor& offsets) {
  const int64_t B = images_uint8.size(0), H = images_uint8.size(1), W = images_uint8.size(2);
  const int64_t h = crop_extent(H, crop_ratio), w = crop_extent(W, crop_ratio);
  const torch::Tensor chw = images_uint8.permute({0, 3, 1, 2});
  if (!offsets.defined()) {
    const int64_t top = (H - h) / 2, left = (W - w) / 2;
    return chw.slice(2, top, top + h).slice(3, left, left + w).to(torch::kFloat).div(255.0);
  }
  if (offsets.size(0) != B) throw std::invalid_argument("crop_images needs one offset per image");
  std::vector<torch::Tensor> crops;
  crops.reserve(B);
  const auto at = offsets.accessor<int64_t, 2>();
  for (int64_t b = 0; b < B; ++b) {
    crops.push_back(chw[b].slice(1, at[b][0], at[b][0] + h).slice(2, at[b][1], at[b][1] + w));
  }
  return torch::stack(crops).to(torch::kFloat).div(255.0);
}

long count_parameters(torch::nn::Module& module) {
  long n = 0;
  for (const auto& p : module.parameters()) {
    if (p.requires_grad()) n += p.numel();
  }
  return n;
}

}  // namespace lookat::policy
