// The visible observation: the projection and the occlusion rule on a made-up
// segmentation, and the features of a live world against its geometry.
#include "sim/visibility.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/world.h"

namespace lookat::sim {
namespace {

constexpr int kCube = 7, kArm = 3;

// A camera at the origin looking down -z (MuJoCo's convention), 90 degrees
// high: a point at depth 1 and height 1 sits on the image's top edge.
PinholeCamera straight_down_z() { return {Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), std::numbers::pi / 2}; }

SegmentedView blank(int size) {
  return {size, size, std::vector<int>(static_cast<size_t>(size) * size, -1),
          std::vector<float>(static_cast<size_t>(size) * size, 2.0f)};
}

void paint(SegmentedView& v, int row0, int row1, int col0, int col1, int geom, float depth) {
  for (int r = row0; r < row1; ++r) {
    for (int c = col0; c < col1; ++c) {
      v.geom[static_cast<size_t>(r) * v.width + c] = geom;
      v.depth[static_cast<size_t>(r) * v.width + c] = depth;
    }
  }
}

TEST(Visibility, ASurfacePointIsSeenWhereItsPixelShowsItsObjectAndHiddenBehindAnother) {
  SegmentedView view = blank(10);
  // Right of centre by a quarter of the half-width, above by a half: pixel (2, 6).
  const Keypoint corner{"cube.corner", {0.25 * 2.0, 0.5 * 2.0, -2.0}, {kCube}, false};
  paint(view, 2, 3, 6, 7, kCube, 2.0f);
  const auto f = keypoint_features(corner, straight_down_z(), view);
  EXPECT_NEAR(f[0], 0.25, 1e-12);
  EXPECT_NEAR(f[1], -0.5, 1e-12);
  EXPECT_NEAR(f[2], 2.0, 1e-12);
  EXPECT_EQ(f[3], 1.0);
  paint(view, 2, 3, 6, 7, kArm, 1.0f);  // the arm in front of it
  EXPECT_EQ(keypoint_features(corner, straight_down_z(), view), (std::array<double, 4>{0, 0, 0, 0}));
}

TEST(Visibility, PointsOutsideTheImageOrBehindTheCameraAreUnseen) {
  SegmentedView view = blank(10);
  paint(view, 0, 10, 0, 10, kCube, 1.0f);  // the object fills the view
  const auto unseen = std::array<double, 4>{0, 0, 0, 0};
  EXPECT_EQ(keypoint_features({"k", {1.5, 0, -1}, {kCube}, false}, straight_down_z(), view), unseen);  // right of it
  EXPECT_EQ(keypoint_features({"k", {0, 0, 1}, {kCube}, false}, straight_down_z(), view), unseen);     // behind
  EXPECT_EQ(keypoint_features({"k", {0, 0, -1}, {kCube}, false}, straight_down_z(), view)[3], 1.0);
}

TEST(Visibility, AnInteriorPointIsTheCentroidOfItsObjectsVisiblePixels) {
  SegmentedView view = blank(10);
  const Keypoint centre{"cube.centre", {100, 100, 100}, {kCube, kCube + 1}, true};  // its own position is not used
  EXPECT_EQ(keypoint_features(centre, straight_down_z(), view), (std::array<double, 4>{0, 0, 0, 0}));
  paint(view, 0, 2, 0, 2, kCube, 1.0f);      // top-left 2x2 block at depth 1
  paint(view, 0, 2, 2, 4, kCube + 1, 3.0f);  // and its neighbour at depth 3, another of its geoms
  const auto f = keypoint_features(centre, straight_down_z(), view);
  EXPECT_NEAR(f[0], (2.0 - 5.0) / 5.0, 1e-12);  // centroid column 2.0 of 10
  EXPECT_NEAR(f[1], (1.0 - 5.0) / 5.0, 1e-12);  // centroid row 1.0
  EXPECT_NEAR(f[2], 2.0, 1e-6);
  EXPECT_EQ(f[3], 1.0);
}

TEST(Visibility, ALiveCubesCentroidLiesAmongItsProjectedCornersAndAtTheirDepth) {
  // At the home pose the ego camera looks at the table: the segmentation (ids
  // decoded from the rendered colours, depth from the depth buffer) and the
  // pinhole projection of the corners must agree about where the cube is.
  World world("pick_place", robot::default_model());
  world.reset(3);
  EXPECT_EQ(world.visible_state(), std::vector<double>(24, 0.0));  // parked: the camera looks away
  for (int i = 0; i < 150; ++i) world.step(world.model().home);
  const std::vector<std::string> labels = world.visible_labels();
  ASSERT_EQ(labels.size(), 24u);
  EXPECT_EQ(labels[0], "cube.centre.u");
  EXPECT_EQ(labels[23], "goal.centre.visible");
  const std::vector<double> f = world.visible_state();
  ASSERT_EQ(f[3], 1.0) << "the cube is not in view at the home pose";
  double u = 0, v = 0, depth = 0;
  int corners = 0;
  for (int k = 1; k <= 4; ++k) {
    if (f[4 * k + 3] == 0) continue;
    u += f[4 * k];
    v += f[4 * k + 1];
    depth += f[4 * k + 2];
    ++corners;
  }
  ASSERT_GE(corners, 3);
  // A 5 cm cube at about half a metre spans some 0.2 of the half-image.
  EXPECT_NEAR(f[0], u / corners, 0.08);
  EXPECT_NEAR(f[1], v / corners, 0.12);  // the visible side faces pull the centroid below the top face
  EXPECT_NEAR(f[2], depth / corners, 0.04);
  EXPECT_GT(f[2], 0.1);
}

}  // namespace
}  // namespace lookat::sim
