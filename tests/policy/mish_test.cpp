#include <gtest/gtest.h>

#include <torch/torch.h>

#include "policy/mish.h"

namespace lookat::policy {
namespace {

// Every float from -30 to 30 in steps of 6e-4, with the tails where exp
// saturates or vanishes.
torch::Tensor probe_points() {
  const torch::Tensor tails = torch::tensor({-1.0e4f, -200.0f, -88.0f, -50.0f, 20.0f, 50.0f, 89.0f, 1.0e4f});
  return torch::cat({torch::linspace(-30.0, 30.0, 100001, torch::kFloat), tails});
}

// |a - b| within a few float roundings of b, the double reference (the
// derivative crosses 0 near x = -1.19, so an absolute term too).
void expect_close(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor error = (a.to(torch::kDouble) - b).abs();
  const torch::Tensor allowed = 8e-7 * b.abs() + 2e-7;
  const torch::Tensor worst = (error - allowed).argmax();
  EXPECT_TRUE((error <= allowed).all().item<bool>())
      << "at x index " << worst.item<int64_t>() << ": " << a.to(torch::kDouble)[worst].item<double>() << " against "
      << b[worst].item<double>();
}

TEST(Mish, MatchesLibtorchsMishAndItsGradientInDouble) {
  const torch::Tensor x = probe_points().requires_grad_();
  const torch::Tensor x_double = x.detach().to(torch::kDouble).requires_grad_();
  const torch::Tensor y = policy::mish(x);
  const torch::Tensor y_double = torch::mish(x_double);
  expect_close(y.detach(), y_double.detach());

  y.backward(torch::ones_like(y));
  y_double.backward(torch::ones_like(y_double));
  expect_close(x.grad(), x_double.grad());
}

TEST(Mish, TakesStridedInputAndRecordsNoGraphWithoutGradients) {
  torch::manual_seed(1);
  const torch::Tensor x = torch::randn({64, 16, 40}) * 4;
  const torch::Tensor strided = x.transpose(1, 2);
  ASSERT_FALSE(strided.is_contiguous());
  EXPECT_TRUE(torch::equal(policy::mish(strided), policy::mish(strided.contiguous())));
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor y = policy::mish(x.clone().requires_grad_());
    EXPECT_FALSE(y.requires_grad());
  }
  // Other dtypes keep libtorch's own.
  const torch::Tensor x_double = x.to(torch::kDouble);
  EXPECT_TRUE(torch::equal(policy::mish(x_double), torch::mish(x_double)));
}

}  // namespace
}  // namespace lookat::policy
