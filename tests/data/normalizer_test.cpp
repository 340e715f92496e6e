#include "data/normalizer.h"

#include <gtest/gtest.h>

namespace lookat::data {
namespace {

TEST(Normalizer, RoundTripsAndHandlesConstantDimensions) {
  Eigen::MatrixXd rows(3, 3);
  rows << 0, 5, 1, 2, 5, -1, 4, 5, 0;
  const Normalizer n = Normalizer::fit(rows);
  EXPECT_TRUE(n.normalize(Eigen::Vector3d(0, 5, -1)).isApprox(Eigen::Vector3d(-1, 0, -1)));
  EXPECT_TRUE(n.normalize(Eigen::Vector3d(4, 5, 1)).isApprox(Eigen::Vector3d(1, 0, 1)));
  const Eigen::Vector3d x(1.3, 5, 0.2);
  EXPECT_TRUE(n.unnormalize(n.normalize(x)).isApprox(x, 1e-12));
  const Normalizer back = Normalizer::from_json(n.to_json());
  EXPECT_EQ(back.lower(), n.lower());
  EXPECT_EQ(back.upper(), n.upper());
}

}  // namespace
}  // namespace lookat::data
