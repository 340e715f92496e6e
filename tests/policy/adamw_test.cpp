#include <gtest/gtest.h>

#include <torch/torch.h>

#include <sstream>

#include "policy/adamw.h"

namespace lookat::policy {
namespace {

torch::nn::Sequential two_layers() {
  torch::manual_seed(3);
  return torch::nn::Sequential(torch::nn::Linear(40, 300), torch::nn::Linear(300, 7));
}

torch::optim::AdamWOptions options() { return torch::optim::AdamWOptions(1e-3).weight_decay(1e-2); }

// The same gradients, drawn per step, on both models.
void set_gradients(torch::nn::Sequential& model, int step) {
  torch::manual_seed(100 + step);
  for (auto& p : model->parameters()) p.mutable_grad() = torch::randn_like(p) * (step + 1);
}

void expect_same(torch::nn::Sequential& a, torch::nn::Sequential& b) {
  const auto pa = a->parameters(), pb = b->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    const double scale = pa[i].abs().max().item<double>();
    EXPECT_LE((pa[i] - pb[i]).abs().max().item<double>(), 1e-6 * scale) << "parameter " << i;
  }
}

TEST(AdamW, FusedStepFollowsLibtorchsAdamWAndItsCheckpoints) {
  auto reference = two_layers(), fused = two_layers();
  torch::optim::AdamW reference_optimizer(reference->parameters(), options());
  torch::optim::AdamW fused_optimizer(fused->parameters(), options());
  for (int step = 0; step < 6; ++step) {
    set_gradients(reference, step);
    set_gradients(fused, step);
    reference_optimizer.step();
    adamw_step(fused_optimizer);
  }
  expect_same(reference, fused);
  // The parameters moved: the comparison is not of two untouched models.
  EXPECT_GT((reference->parameters()[0] - two_layers()->parameters()[0]).abs().max().item<double>(), 1e-3);

  // Its state saves as libtorch's does: a libtorch AdamW loaded from it
  // continues as the fused step does.
  std::stringstream saved;
  {
    torch::serialize::OutputArchive archive;
    fused_optimizer.save(archive);
    archive.save_to(saved);
  }
  torch::optim::AdamW loaded(reference->parameters(), options());
  {
    torch::serialize::InputArchive archive;
    archive.load_from(saved);
    loaded.load(archive);
  }
  for (int step = 6; step < 9; ++step) {
    set_gradients(reference, step);
    set_gradients(fused, step);
    loaded.step();
    adamw_step(fused_optimizer);
  }
  expect_same(reference, fused);
}

TEST(AdamW, AmsgradTakesLibtorchsStep) {
  auto reference = two_layers(), fused = two_layers();
  torch::optim::AdamW reference_optimizer(reference->parameters(), options().amsgrad(true));
  torch::optim::AdamW fused_optimizer(fused->parameters(), options().amsgrad(true));
  for (int step = 0; step < 3; ++step) {
    set_gradients(reference, step);
    set_gradients(fused, step);
    reference_optimizer.step();
    adamw_step(fused_optimizer);
  }
  for (size_t i = 0; i < reference->parameters().size(); ++i) {
    EXPECT_TRUE(torch::equal(reference->parameters()[i], fused->parameters()[i]));
  }
}

}  // namespace
}  // namespace lookat::policy
