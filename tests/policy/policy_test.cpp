#include <gtest/gtest.h>

#include "support/dataset_file.h"
#include "support/motion_dataset.h"
#include "support/temp_dir.h"
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>

#include "base/cpu.h"
#include "data/dataset.h"
#include "base/json_file.h"
#include "policy/batches.h"
#include "policy/config.h"
#include "policy/corpus.h"
#include "policy/diffusion.h"
#include "policy/flop_counter.h"
#include "policy/network.h"
#include "policy/policy.h"
#include "policy/run_files.h"
#include "policy/schedule.h"

namespace lookat::policy {
namespace {

namespace fs = std::filesystem;

TEST(PolicyConfig, PresetsLoadAndOverridesApply) {
  for (const std::string& name : preset_names()) EXPECT_NO_THROW(load_config(name)) << name;
  PolicyConfig c = load_config("cpu");
  EXPECT_EQ(c.down_dims, (std::vector<int>{64, 128, 256}));
  apply_override(c, "down_dims=[32, 64]");
  apply_override(c, "obs=state");
  apply_override(c, "lr=3e-4");
  EXPECT_EQ(c.down_dims, (std::vector<int>{32, 64}));
  EXPECT_EQ(c.obs, ObsMode::privileged);  // "state" is privileged's old name
  EXPECT_NE(to_yaml(c).find("obs: privileged"), std::string::npos);
  EXPECT_DOUBLE_EQ(c.lr, 3e-4);
  // The YAML a run stores reads back to the same settings.
  EXPECT_EQ(to_yaml(parse_config(to_yaml(c), "round trip")), to_yaml(c));
  const PolicyConfig paper = load_config("paper");
  EXPECT_EQ(paper.down_dims, (std::vector<int>{256, 512, 1024}));
  EXPECT_EQ(paper.encoder, Encoder::resnet18);
}

void expect_error(const std::function<void()>& f, const std::string& message) {
  try {
    f();
    FAIL() << "no error, expected: " << message;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(PolicyConfig, BadSettingsNameTheProblem) {
  PolicyConfig c = load_config("cpu");
  expect_error([&] { apply_override(c, "hoizon=16"); }, "unknown key 'hoizon'");
  expect_error([&] { apply_override(c, "horizon=sixteen"); }, "'horizon' must be an integer");
  expect_error([&] { apply_override(c, "horizon=10"); }, "horizon must be a multiple of 4");
  expect_error([&] { apply_override(c, "down_dims=64"); }, "must be a list of integers");
  expect_error([&] { apply_override(c, "obs=video"); }, "obs must be image or privileged or visible or state");
  expect_error([&] { apply_override(c, "lr=-1"); }, "lr must be positive");
  expect_error([&] { apply_override(c, "horizon"); }, "must look like key=value");
  expect_error([&] { parse_config("horizon: [16\nobs: image", "bad.yaml"); }, "bad.yaml: YAML syntax error");
  expect_error([&] { load_config("gpu"); }, "unknown preset 'gpu'");
  expect_error([&] { apply_override(c, "device=gpu"); }, "device must be cpu, cuda or cuda:N");
  expect_error([&] { apply_override(c, "device=cuda:x"); }, "device must be cpu, cuda or cuda:N");
  expect_error([&] { apply_override(c, "steps_per_epoch=-1"); }, "steps_per_epoch must not be negative");
  expect_error([&] { apply_override(c, "head=consistency"); }, "head must be diffusion or flow");
  expect_error([&] { apply_override(c, "flow_steps=0"); }, "flow_steps must be in [1, num_train_timesteps]");
  EXPECT_EQ(to_yaml(c), to_yaml(load_config("cpu")));  // failed overrides changed nothing
}

TEST(Schedule, SquaredCosineBetasAndClosedForms) {
  const NoiseSchedule s(100);
  const auto f = [](double t) { return std::pow(std::cos((t + 0.008) / 1.008 * std::numbers::pi / 2), 2); };
  // The product of the uncapped betas telescopes to alpha_bar(t + 1) / alpha_bar(0).
  for (int t = 0; t < 90; ++t) EXPECT_NEAR(s.alphas_cumprod()[t], f((t + 1) / 100.0) / f(0.0), 1e-12) << t;
  EXPECT_NEAR(s.betas().back(), 0.999, 1e-12);  // capped
  EXPECT_EQ(s.ddim_timesteps(10), (std::vector<int>{90, 80, 70, 60, 50, 40, 30, 20, 10, 0}));
  const auto k = s.ddpm(50);
  const double abar = s.alpha_bar(50), abar_prev = s.alpha_bar(49), beta = 1 - abar / abar_prev;
  EXPECT_NEAR(k.x0, std::sqrt(abar_prev) * beta / (1 - abar), 1e-15);
  EXPECT_NEAR(k.sigma * k.sigma, (1 - abar_prev) / (1 - abar) * beta, 1e-15);
  EXPECT_EQ(s.ddpm(0).sigma, 0.0);
}

TEST(Diffusion, DdimStepIsTheClosedForm) {
  PolicyConfig c = load_config("tiny");
  DiffusionPolicy model(c, Shapes{3, 2, 0, 0});
  const torch::Tensor x = torch::tensor({{0.3f, -0.2f}}).view({1, 1, 2});
  const torch::Tensor eps = torch::tensor({{0.1f, 0.5f}}).view({1, 1, 2});
  const NoiseSchedule& s = model->schedule;
  const int t = 60, t_prev = 50;
  const torch::Tensor out = model->ddim_step(x, eps, t, t_prev);
  for (int i = 0; i < 2; ++i) {
    const double xv = x.view({-1})[i].item<double>(), ev = eps.view({-1})[i].item<double>();
    double x0 = (xv - std::sqrt(1 - s.alpha_bar(t)) * ev) / std::sqrt(s.alpha_bar(t));
    x0 = std::clamp(x0, -1.0, 1.0);
    const double e2 = (xv - std::sqrt(s.alpha_bar(t)) * x0) / std::sqrt(1 - s.alpha_bar(t));
    const double expected = std::sqrt(s.alpha_bar(t_prev)) * x0 + std::sqrt(1 - s.alpha_bar(t_prev)) * e2;
    EXPECT_NEAR(out.view({-1})[i].item<double>(), expected, 1e-6);
  }
  // The last step lands on the clipped x0 itself.
  const torch::Tensor last = model->ddim_step(x, eps, 0, -10);
  EXPECT_LE(last.abs().max().item<double>(), 1.0 + 1e-6);
}

TEST(Diffusion, OutputShapesForEveryPreset) {
  for (const std::string& name : preset_names()) {
    for (const ObsMode obs : {ObsMode::privileged, ObsMode::image}) {
      PolicyConfig c = load_config(name);
      c.obs = obs;
      const int side = obs == ObsMode::image ? 64 : 0;
      const Shapes shapes{12, 10, side, side};
      DiffusionPolicy model(c, shapes);
      const torch::Tensor states = torch::zeros({2, c.n_obs_steps, 12});
      const torch::Tensor images = side ? torch::zeros({2, c.n_obs_steps, 64, 64, 3}, torch::kUInt8) : torch::Tensor();
      const torch::Tensor actions = torch::zeros({2, c.horizon, 10});
      EXPECT_EQ(model->loss(images, states, actions, draw_training(c, shapes, {0, 1})).dim(), 0)
          << name << " " << to_string(obs);
      const torch::Tensor chunk = model->sample_diffusion(images, states, true, 2);
      EXPECT_EQ(chunk.sizes(), (std::vector<int64_t>{2, c.horizon, 10})) << name << " " << to_string(obs);
    }
  }
}

// precision: bf16 runs the image encoder's convolutions in bf16 (CPU
// autocast) and keeps the loss to float tolerance of fp32's on the same batch
// and weights; auto picks bf16 only where the CPU has bf16 instructions.
TEST(Diffusion, Bf16EncoderKeepsTheLossOfFp32) {
  PolicyConfig c = load_config("cpu");
  c.threads = 1;
  const Shapes shapes{12, 10, 48, 48};
  c.precision = Precision::fp32;
  torch::manual_seed(3);
  DiffusionPolicy fp32(c, shapes);
  c.precision = Precision::bf16;
  torch::manual_seed(3);
  DiffusionPolicy bf16(c, shapes);
  ASSERT_FALSE(fp32->encoder->bf16);
  ASSERT_TRUE(bf16->encoder->bf16);
  torch::manual_seed(4);
  const torch::Tensor images = torch::randint(0, 256, {4, c.n_obs_steps, 48, 48, 3}, torch::kUInt8);
  const torch::Tensor states = torch::randn({4, c.n_obs_steps, 12});
  const torch::Tensor actions = torch::randn({4, c.horizon, 10}).clamp(-1, 1);
  const TrainingDraws draws = draw_training(c, shapes, {1, 2, 3, 4});
  const torch::Tensor a = fp32->loss(images, states, actions, draws), b = bf16->loss(images, states, actions, draws);
  EXPECT_EQ(b.scalar_type(), torch::kFloat);
  EXPECT_NEAR(b.item<double>(), a.item<double>(), 0.02 * a.item<double>());
  // bf16 is really in effect: the features differ, a little.
  const torch::Tensor fa = fp32->condition(images, states, draws.crop_offsets);
  const torch::Tensor fb = bf16->condition(images, states, draws.crop_offsets);
  const double rel = ((fa - fb).abs().max() / fa.abs().max()).item<double>();
  EXPECT_GT(rel, 0.0);
  EXPECT_LT(rel, 0.05);
  a.backward();
  b.backward();
  const torch::Tensor ga = fp32->encoder->head->weight.grad(), gb = bf16->encoder->head->weight.grad();
  EXPECT_GT(torch::cosine_similarity(ga.flatten(), gb.flatten(), 0).item<double>(), 0.98);
  c.precision = Precision::automatic;
  const bool bf16_cpu = base::cpu_has("avx512_bf16") || base::cpu_has("amx_bf16");
  EXPECT_EQ(resolved_precision(c), bf16_cpu ? Precision::bf16 : Precision::fp32);
  apply_override(c, "precision=fp32");
  EXPECT_EQ(c.precision, Precision::fp32);
  EXPECT_THROW(apply_override(c, "precision=half"), std::invalid_argument);
}

TEST(Diffusion, ASamplesDrawsDependOnItsKeyAloneNotOnItsBatch) {
  PolicyConfig c = load_config("cpu");
  const Shapes shapes{12, 10, 32, 32};
  const TrainingDraws pair = draw_training(c, shapes, {7, 99});
  const TrainingDraws alone = draw_training(c, shapes, {99});
  EXPECT_TRUE(torch::equal(pair.noise[1], alone.noise[0]));
  EXPECT_TRUE(torch::equal(pair.timesteps[1], alone.timesteps[0]));
  EXPECT_TRUE(torch::equal(pair.crop_offsets.slice(0, c.n_obs_steps), alone.crop_offsets));
  EXPECT_FALSE(torch::equal(pair.noise[0], pair.noise[1]));
  // Crops stay inside the image: 32 px cropped to crop_ratio.
  const int64_t room = 32 - crop_extent(32, c.crop_ratio);
  EXPECT_GE(pair.crop_offsets.min().item<int64_t>(), 0);
  EXPECT_LE(pair.crop_offsets.max().item<int64_t>(), room);
  EXPECT_EQ(pair.noise.sizes(), (std::vector<int64_t>{2, c.horizon, 10}));
}

TEST(Batches, TheStreamIsAPermutationPerPassWhateverTheBatch) {
  SampleStream a(10, 3), b(10, 3), other_seed(10, 4);
  std::vector<long> first_pass, second_pass;
  for (long i = 0; i < 10; ++i) first_pass.push_back(a.at(i).window);
  for (long i = 10; i < 20; ++i) second_pass.push_back(a.at(i).window);
  std::vector<long> sorted = first_pass;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<long>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_NE(first_pass, second_pass);
  // Read out of order (as a rank reads its share), the same samples and keys.
  for (long i = 19; i >= 10; --i) EXPECT_EQ(b.at(i).window, second_pass[i - 10]);
  EXPECT_EQ(b.at(15).key, a.at(15).key);
  EXPECT_NE(a.at(3).key, a.at(13).key);  // a window's draws differ between passes
  bool differs = false;
  for (long i = 0; i < 10; ++i) differs |= other_seed.at(i).window != first_pass[i];
  EXPECT_TRUE(differs);
}

// The GEMM over unfolded windows that single chunks take (and short
// sequences on a CPU without AVX-512; checked on every CPU) computes
// libtorch's convolution: the same output and the same gradients
// (input, weight, bias) to float rounding, for the U-Net's kernels (5, and
// the residual's 1), at the lengths it takes in a batch of 32 (64 and 128
// windows), at one it leaves to oneDNN there, and at a batch of one, where it
// takes every length.
TEST(Network, ShortSequenceConvolutionsAreOneDnnsToFloatRounding) {
  torch::manual_seed(3);
  for (const auto& [in, out, kernel, length, batch] :
       {std::tuple<int, int, int, int, int64_t>{64, 128, 5, 4, kGemmConv1dMinRows / 2}, {256, 64, 1, 4, kGemmConv1dMinRows / 2},
        {10, 32, 5, 2, kGemmConv1dMinRows / 2}, {32, 32, 5, 16, kGemmConv1dMinRows / 2}, {256, 128, 5, 16, 1},
        {10, 64, 5, 16, 1}, {128, 128, 5, 8, 1}, {512, 256, 1, 4, 1}}) {
    SCOPED_TRACE(std::to_string(in) + "->" + std::to_string(out) + " k" + std::to_string(kernel) + " L" +
                 std::to_string(length) + " B" + std::to_string(batch));
    torch::nn::Conv1d conv(torch::nn::Conv1dOptions(in, out, kernel).padding(kernel / 2));
    const torch::Tensor x = torch::randn({batch, in, length}, torch::requires_grad());
    const torch::Tensor upstream = torch::randn({batch, out, length});
    const auto run = [&](bool gemm_path) {
      conv->zero_grad();
      if (x.grad().defined()) x.grad().zero_();
      const torch::Tensor y = gemm_path ? gemm_conv1d(*conv, x) : conv->forward(x);
      (y * upstream).sum().backward();
      return std::vector<torch::Tensor>{y.detach().clone(), x.grad().clone(), conv->weight.grad().clone(),
                                        conv->bias.grad().clone()};
    };
    const std::vector<torch::Tensor> ours = run(true), onednn = run(false);
    ASSERT_EQ(ours[0].sizes(), onednn[0].sizes());
    for (size_t i = 0; i < ours.size(); ++i) {
      const double scale = onednn[i].abs().max().item<double>();
      EXPECT_LT((ours[i] - onednn[i]).abs().max().item<double>(), 1e-5 * scale + 1e-6) << "tensor " << i;
    }
  }
}

// The counter's FLOPs are the layers' multiply-adds x 2: a strided conv1d,
// a strided conv2d, a transposed conv1d and a linear layer forward, and their
// backward: twice the forward where the input wants its gradient, once where
// only the weights do.
TEST(FlopCounter, CountsConvolutionsAndMatrixProductsForwardAndBackward) {
  FlopCounter counter;
  namespace nn = torch::nn;
  const auto forward_and_backward = [&](auto& layer, const torch::Tensor& x) {
    counter.take();
    const torch::Tensor y = layer->forward(x);
    const double forward = counter.take();
    y.sum().backward();
    return std::pair{forward, counter.take()};
  };
  {
    nn::Conv1d conv(nn::Conv1dOptions(6, 8, 3).stride(2).padding(1));  // 10 steps -> 5
    const auto [fwd, bwd] = forward_and_backward(conv, torch::randn({4, 6, 10}, torch::requires_grad()));
    EXPECT_DOUBLE_EQ(fwd, 2.0 * 4 * 8 * 6 * 3 * 5);
    EXPECT_DOUBLE_EQ(bwd, 2 * fwd);
  }
  {
    nn::Conv2d conv(nn::Conv2dOptions(3, 5, 8).stride(4).padding(3));  // 96 x 96 -> 24 x 24, as the encoder's first
    const auto [fwd, bwd] = forward_and_backward(conv, torch::randn({2, 3, 96, 96}));
    EXPECT_DOUBLE_EQ(fwd, 2.0 * 2 * 5 * 3 * 64 * 24 * 24);
    EXPECT_DOUBLE_EQ(bwd, fwd);  // an image wants no gradient: only the weights'
  }
  {
    nn::ConvTranspose1d conv(nn::ConvTranspose1dOptions(6, 4, 4).stride(2).padding(1));  // 5 steps -> 10
    const auto [fwd, bwd] = forward_and_backward(conv, torch::randn({3, 6, 5}, torch::requires_grad()));
    EXPECT_DOUBLE_EQ(fwd, 2.0 * 3 * 6 * 4 * 4 * 5);
    EXPECT_DOUBLE_EQ(bwd, 2 * fwd);
  }
  {
    nn::Linear linear(7, 9);
    const auto [fwd, bwd] = forward_and_backward(linear, torch::randn({5, 7}, torch::requires_grad()));
    EXPECT_DOUBLE_EQ(fwd, 2.0 * 5 * 7 * 9);
    EXPECT_DOUBLE_EQ(bwd, 2 * fwd);
  }
  EXPECT_THROW(FlopCounter second, std::logic_error);
}

TEST(Diffusion, PaperPresetHasTheReferenceParameterCounts) {
  PolicyConfig c = load_config("paper");
  // U-Net 256/512/1024 with a 148-wide observation condition: about 65 M.
  ConditionalUnet1d unet(10, 148, c);
  EXPECT_NEAR(count_parameters(*unet) / 1e6, 65.0, 65.0 * 0.05);
  ImageEncoder resnet(c, 86, 86);
  EXPECT_NEAR(count_parameters(*resnet) / 1e6, 11.2, 11.2 * 0.05);
  // With 512-wide image features per observation step, about 80 M.
  ConditionalUnet1d with_images(10, 2 * (512 + 10), c);
  EXPECT_NEAR(count_parameters(*with_images) / 1e6, 80.0, 80.0 * 0.05);
}

// Half the demonstrations go to -0.8, half to +0.8, from the same
// observation: both heads learn both modes, the flow head in its default 4
// Euler steps (a single step would give their mean), with few samples between.
void expect_both_modes_learned(Head head) {
  torch::manual_seed(0);
  PolicyConfig c = load_config("tiny");
  c.lr = 3e-3;
  c.head = head;
  const Shapes shapes{1, 1, 0, 0};
  DiffusionPolicy model(c, shapes);
  torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(c.lr));
  const int B = 64;
  std::vector<std::uint64_t> keys(B);
  const torch::Tensor states = torch::zeros({B, c.n_obs_steps, 1});
  for (int step = 0; step < 400; ++step) {
    const torch::Tensor sign = torch::randint(0, 2, {B, 1, 1}).to(torch::kFloat) * 2 - 1;
    const torch::Tensor actions = (0.8 * sign).expand({B, c.horizon, 1});
    optimizer.zero_grad();
    for (int b = 0; b < B; ++b) keys[b] = static_cast<std::uint64_t>(step * B + b);
    model->loss(torch::Tensor(), states, actions, draw_training(c, shapes, keys)).backward();
    optimizer.step();
  }
  model->eval();
  const torch::Tensor chunk = model->sample(torch::Tensor(), torch::zeros({200, c.n_obs_steps, 1}));
  const torch::Tensor mean = chunk.mean({1, 2});
  const double high = (mean > 0.5).to(torch::kFloat).mean().item<double>();
  const double low = (mean < -0.5).to(torch::kFloat).mean().item<double>();
  EXPECT_GT(high, 0.2);
  EXPECT_GT(low, 0.2);
  EXPECT_GT(high + low, 0.9);  // few samples between the modes
}

TEST(Diffusion, LearnsBothModesOfATwoModeActionDistribution) { expect_both_modes_learned(Head::diffusion); }

TEST(FlowHead, LearnsBothModesOfATwoModeActionDistribution) { expect_both_modes_learned(Head::flow); }

// The sampler tells the U-Net the training step of each Euler step's time:
// flow_step undoes flow_time on every trained step and stays within them at
// the path's ends.
TEST(FlowHead, FlowStepIsFlowTimesInverseWithinTheTrainedSteps) {
  PolicyConfig c = load_config("tiny");
  c.head = Head::flow;
  DiffusionPolicy flow(c, Shapes{3, 2, 0, 0});
  const int T = c.num_train_timesteps;
  const torch::Tensor times = flow->flow_time(torch::arange(T, torch::kLong));
  for (int t = 0; t < T; ++t) EXPECT_NEAR(flow->flow_step(times[t].item<double>()), t, 1e-4) << t;
  EXPECT_EQ(flow->flow_step(0.0), 0.0);
  EXPECT_EQ(flow->flow_step(1.0), T - 1.0);
}

// The flow head's samplers are its own: a chunk from per-row generators
// repeats, its Euler steps move it (one step is not four), and asking a
// head for the other's sampler is refused.
TEST(FlowHead, SamplesRepeatPerGeneratorAndEachHeadKeepsItsSampler) {
  torch::manual_seed(1);
  PolicyConfig c = load_config("tiny");
  c.head = Head::flow;
  DiffusionPolicy flow(c, Shapes{3, 2, 0, 0});
  flow->eval();
  const torch::Tensor states = torch::rand({2, c.n_obs_steps, 3});
  const auto generators = [] {
    return std::vector<at::Generator>{at::detail::createCPUGenerator(7), at::detail::createCPUGenerator(8)};
  };
  const torch::Tensor a = flow->sample(torch::Tensor(), states, generators());
  EXPECT_EQ(a.sizes(), (std::vector<int64_t>{2, c.horizon, 2}));
  EXPECT_TRUE(torch::equal(a, flow->sample(torch::Tensor(), states, generators())));
  EXPECT_TRUE(torch::equal(a, flow->sample_flow(torch::Tensor(), states, c.flow_steps, generators())));
  EXPECT_FALSE(torch::allclose(a, flow->sample_flow(torch::Tensor(), states, 1, generators())));
  EXPECT_THROW(flow->sample_diffusion(torch::Tensor(), states, true, 10), std::logic_error);
  c.head = Head::diffusion;
  DiffusionPolicy diffusion(c, Shapes{3, 2, 0, 0});
  EXPECT_THROW(diffusion->sample_flow(torch::Tensor(), states, 4), std::logic_error);
}

using testing::TempDir;

fs::path make_dataset(const TempDir& dir) { return testing::write_motion_dataset(dir.path()); }

std::vector<Eigen::VectorXd> act_once(const fs::path& run, const std::string& checkpoint = "latest") {
  Policy policy(run, checkpoint);
  torch::manual_seed(123);
  Observation obs{Eigen::VectorXd::Constant(13, 0.1), {}};  // L_E state (10) + object (3)
  return policy.act({{obs, obs}})[0];
}

TEST(Corpus, VisibleModeReadsTheRecordedKeypointsAndRefusesADatasetWithout) {
  TempDir dir;
  const fs::path without = make_dataset(dir);
  try {
    load_corpus(without, spaces::by_name("L_E"), ObsMode::visible, robot::default_model());
    FAIL() << "a dataset without obs/visible trained a visible policy";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no visible keypoints"), std::string::npos) << e.what();
  }
  std::vector<data::Episode> episodes(2);
  for (int e = 0; e < 2; ++e) {
    episodes[e].seed = e;
    for (int t = 0; t < 10; ++t) {
      episodes[e].qpos.push_back(robot::default_model().home);
      episodes[e].actions.push_back(robot::default_model().home);
      episodes[e].object.push_back({9.0, 9.0, 9.0});
      episodes[e].visible.push_back({0.1 * t, -0.2, 0.5, 1.0});
    }
  }
  const fs::path with = testing::write_dataset(dir.path(), "seen", episodes, {"a", "b", "c"}, "pick_place",
                                               {"k.u", "k.v", "k.depth", "k.visible"});
  const Corpus c = load_corpus(with, spaces::by_name("L_E"), ObsMode::visible, robot::default_model());
  ASSERT_EQ(c.states.cols(), 10 + 4);  // L_E state, then the keypoint; no object state
  EXPECT_DOUBLE_EQ(c.states(3, 10), 0.3);
  EXPECT_DOUBLE_EQ(c.states(3, 13), 1.0);
  EXPECT_EQ(c.images.defined(), false);  // no image is loaded
}

TEST(Training, CheckpointsResumeAndRefuseTheWrongSpace) {
  TempDir dir;
  const fs::path data = make_dataset(dir);
  TrainOptions o;
  o.model = &robot::default_model();
  o.data = data;
  o.space = &spaces::by_name("L_E");
  o.config = load_config("tiny");
  o.config.epochs = 4;
  o.out = dir / "straight";
  std::vector<double> losses;
  train(o, [&](const EpochReport& e) { losses.push_back(e.loss); }, [] { return false; });
  ASSERT_EQ(losses.size(), 4u);
  EXPECT_LT(losses.back(), losses.front());
  for (const char* f : {"config.yaml", "run.json", "metrics.jsonl", "checkpoints/latest.pt", "checkpoints/epoch_2.pt",
                        "checkpoints/epoch_4.pt"}) {
    EXPECT_TRUE(fs::exists(o.out / f)) << f;
  }
  // Loading a checkpoint twice gives bit-identical actions.
  const auto a = act_once(o.out);
  EXPECT_EQ(a, act_once(o.out));
  EXPECT_EQ(a.size(), 4u);  // n_action_steps
  EXPECT_EQ(a[0].size(), 10);

  // Stopped after epoch 2, then resumed: the same weights as the straight run.
  TrainOptions s = o;
  s.out = dir / "stopped";
  int reports = 0;
  const TrainResult stopped = train(s, [&](const EpochReport&) { ++reports; }, [&] { return reports >= 2; });
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_EQ(stopped.epochs_done, 2);
  s.resume = true;
  train(s, [](const EpochReport&) {}, [] { return false; });
  EXPECT_EQ(act_once(s.out), a);
  {
    // Every weight, of the model and of its average, is the straight run's.
    const Shapes shapes{13, 10, 0, 0};  // L_E (10) + object state (3)
    DiffusionPolicy model_a(o.config, shapes), ema_a(o.config, shapes), model_b(o.config, shapes), ema_b(o.config, shapes);
    const Checkpoint at_a = load_checkpoint(o.out / "checkpoints/latest.pt", model_a, &ema_a, nullptr);
    const Checkpoint at_b = load_checkpoint(s.out / "checkpoints/latest.pt", model_b, &ema_b, nullptr);
    EXPECT_EQ(at_a.step, at_b.step);
    const auto pa = model_a->parameters(), pb = model_b->parameters(), ea = ema_a->parameters(), eb = ema_b->parameters();
    ASSERT_EQ(pa.size(), pb.size());
    for (size_t i = 0; i < pa.size(); ++i) {
      EXPECT_TRUE(torch::equal(pa[i], pb[i])) << "parameter " << i;
      EXPECT_TRUE(torch::equal(ea[i], eb[i])) << "averaged parameter " << i;
    }
  }

  // Stopped mid-epoch (a preemption's warning), then resumed: the same run,
  // to the bit, its metrics included.
  TrainOptions m = o;
  m.out = dir / "mid_epoch";
  int polls = 0, epochs_seen = 0;
  train(m, [&](const EpochReport&) { ++epochs_seen; }, [&] { return epochs_seen >= 2 && ++polls > 1; });  // at step 2 of epoch 3
  EXPECT_TRUE(fs::exists(m.out / "checkpoints" / "interrupted.pt"));
  m.resume = true;
  train(m, [](const EpochReport&) {}, [] { return false; });
  EXPECT_FALSE(fs::exists(m.out / "checkpoints" / "interrupted.pt"));  // gone once an epoch ends after it
  EXPECT_EQ(act_once(m.out), a);
  std::vector<double> straight_losses, resumed_losses;
  for (const auto& [run, out] : {std::pair{o.out, &straight_losses}, std::pair{m.out, &resumed_losses}}) {
    std::ifstream metrics(run / "metrics.jsonl");
    for (std::string line; std::getline(metrics, line);) out->push_back(nlohmann::json::parse(line).at("loss"));
  }
  EXPECT_EQ(resumed_losses, straight_losses);

  // A run is never replaced or resumed in another space.
  EXPECT_THROW(train(o, [](const EpochReport&) {}, [] { return false; }), std::runtime_error);
  TrainOptions other = s;
  other.space = &spaces::by_name("E_E");
  try {
    train(other, [](const EpochReport&) {}, [] { return false; });
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("trained in space L_E"), std::string::npos) << e.what();
  }
  // A damaged checkpoint is refused with its name.
  std::ofstream(o.out / "checkpoints" / "epoch_2.pt") << "not a checkpoint";
  try {
    Policy broken(o.out, "2");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("epoch_2.pt"), std::string::npos) << e.what();
  }
}

// device=cuda where libtorch has no CUDA (Debian's): refused by name.
TEST(Diffusion, CudaIsRefusedByNameWithoutCuda) {
  if (torch::cuda::is_available()) GTEST_SKIP() << "this libtorch has CUDA: Diffusion.CudaIsUsedWhenPresent runs";
  PolicyConfig c = load_config("tiny");
  c.device = Device{true, -1};
  try {
    DiffusionPolicy model(c, Shapes{13, 10, 32, 32});
    FAIL() << "device=cuda accepted without CUDA";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("this libtorch has no CUDA"), std::string::npos) << e.what();
  }
}

// device=cuda with CUDA: a training step and a sample on the GPU.
TEST(Diffusion, CudaIsUsedWhenPresent) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no CUDA here (Debian's libtorch has none)";
  PolicyConfig c = load_config("tiny");
  c.device = Device{true, -1};
  const Shapes shapes{13, 10, 32, 32};
  DiffusionPolicy model(c, shapes);
  const auto options = torch::TensorOptions().device(model->device);
  const torch::Tensor images = torch::randint(0, 255, {4, c.n_obs_steps, 32, 32, 3}, options.dtype(torch::kUInt8));
  const torch::Tensor states = torch::randn({4, c.n_obs_steps, 13}, options);
  const torch::Tensor actions = torch::randn({4, c.horizon, 10}, options);
  const TrainingDraws draws = draw_training(c, shapes, {1, 2, 3, 4});
  const torch::Tensor loss = model->loss(images, states, actions, draws);
  loss.backward();
  EXPECT_TRUE(std::isfinite(loss.item<double>()));
  const torch::Tensor chunk = model->sample_diffusion(images, states, true, c.ddim_steps, {});
  EXPECT_TRUE(chunk.device().is_cuda());
  EXPECT_EQ(chunk.size(1), c.horizon);
}

TEST(Export, AnExportedPolicyActsAsItsRunAndRefusesDamage) {
  TempDir dir;
  TrainOptions o;
  o.model = &robot::default_model();
  o.space = &spaces::by_name("L_E");
  o.data = make_dataset(dir);
  o.config = load_config("tiny");
  o.config.epochs = 2;
  o.out = dir / "run";
  train(o, [](const EpochReport&) {}, [] { return false; });
  const fs::path exported = dir / "policies" / "tiny_L_E";
  const ExportResult r = export_policy(o.out, "latest", exported, false);
  EXPECT_EQ(r.epoch, 2);
  EXPECT_TRUE(is_exported_policy(exported));
  EXPECT_FALSE(is_exported_policy(o.out));
  // The same actions, the same seeds held out; nothing to train on, no paths.
  EXPECT_EQ(act_once(exported), act_once(o.out));
  EXPECT_EQ(Policy(exported).train_seeds(), Policy(o.out).train_seeds());
  const std::string about = base::read_text_file(exported / "policy.json");
  EXPECT_EQ(about.find(dir.path().string()), std::string::npos) << "an absolute path in policy.json";
  EXPECT_NE(about.find("\"dataset_fingerprint\""), std::string::npos);
  EXPECT_NE(about.find("\"trained_at_commit\""), std::string::npos);
  EXPECT_LT(fs::file_size(exported / "weights.pt"), fs::file_size(o.out / "checkpoints" / "latest.pt"));
  EXPECT_THROW(Policy(exported, "1"), std::invalid_argument);  // it holds epoch 2 only

  // Never over an existing policy without force; with it, replaced whole.
  EXPECT_THROW(export_policy(o.out, "latest", exported, false), std::runtime_error);
  EXPECT_EQ(export_policy(o.out, "latest", exported, true).epoch, 2);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "policies"), fs::directory_iterator{}), 1);

  const auto expect_refused = [&](const std::string& needle) {
    try {
      Policy broken(exported);
      FAIL() << "accepted: " << needle;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  const std::string good = about;
  {  // one flipped byte in the weights
    std::fstream w(exported / "weights.pt", std::ios::in | std::ios::out | std::ios::binary);
    w.seekp(1000);
    w.put('\x5a');
  }
  expect_refused("weights.pt is damaged");
  export_policy(o.out, "latest", exported, true);
  std::string future = good;
  future.replace(future.find("\"format_version\": 2"), 19, "\"format_version\": 9");
  std::ofstream(exported / "policy.json") << future;
  expect_refused("format version 9");
  std::ofstream(exported / "policy.json") << "{\"format\": \"lookat-policy\"";
  expect_refused("policy.json is damaged");
}

// Policies exported in format 1 (the weights' hash with the legacy FNV-1a
// basis; the first cpu study shipped them, kept in tests/fixtures) still load,
// and a damaged copy is still refused, so the old hash is checked, not skipped.
TEST(Export, FormatOnePoliciesStillLoadAndAreChecked) {
  const fs::path shipped = fs::path(LOOKAT_SOURCE_DIR) / "tests/fixtures/format1_policies/pick_place_L_E";
  ASSERT_TRUE(fs::exists(shipped / "policy.json")) << shipped;
  const nlohmann::json about = base::read_json_file(shipped / "policy.json", "");
  ASSERT_EQ(about.at("format_version"), 1);
  const Policy policy(shipped);
  EXPECT_EQ(policy.space().name, "L_E");
  EXPECT_EQ(policy.task(), "pick_place");
  EXPECT_EQ(policy.epoch(), about.at("epoch").get<int>());
  EXPECT_EQ(policy.robot_model_hash(), "");  // exported before it was recorded

  TempDir dir;
  const fs::path copy = dir / "damaged";
  fs::copy(shipped, copy);
  {
    std::fstream w(copy / "weights.pt", std::ios::in | std::ios::out | std::ios::binary);
    w.seekp(5000);
    const char c = static_cast<char>(w.peek());
    w.seekp(5000);
    w.put(static_cast<char>(c ^ 0x01));
  }
  try {
    const Policy damaged(copy);
    ADD_FAILURE() << "a damaged format-1 policy loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("damaged"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lookat::policy
