// An episode's frames as lookat video and lookat browse show them.
#include "view/episode_frames.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "expert/expert.h"
#include "sim/media.h"

namespace lookat::view {
namespace {

double median_abs_difference(const sim::Image& a, const sim::Image& b) {
  std::vector<int> d(a.rgb.size());
  for (size_t i = 0; i < d.size(); ++i) d[i] = std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

TEST(EpisodeFrames, ShowTheRecordedImagesOrRenderThemAgainFromTheStates) {
  const robot::RobotModel& model = robot::default_model();
  sim::World world("pick_place", model, sim::WorldSettings{96, 96, false});
  expert::Expert expert(model);
  const data::Episode recorded = expert::record_episode(world, expert, 4, /*record_images=*/true);
  ASSERT_GT(recorded.length(), 100);
  data::Episode states_only = recorded;
  states_only.rgb.clear();
  states_only.image_width = states_only.image_height = 0;

  EpisodeFrames with_images("pick_place", "ego", recorded, model);
  EpisodeFrames without("pick_place", "ego", states_only, model);
  EXPECT_TRUE(with_images.has_images());
  EXPECT_FALSE(without.has_images());
  for (int t : {0, recorded.length() / 2, recorded.length() - 1}) {
    const sim::Image seen = with_images.camera_view(t);
    ASSERT_EQ(seen.width, 96);
    const size_t bytes = seen.rgb.size();
    EXPECT_TRUE(std::equal(seen.rgb.begin(), seen.rgb.end(), recorded.rgb.begin() + t * bytes)) << t;
    // Posed again from the states, the camera sees what was recorded.
    const sim::Image again = without.camera_view(t);
    ASSERT_EQ(again.rgb.size(), bytes);
    EXPECT_LT(median_abs_difference(seen, again), 1.0) << t;
    EXPECT_LE(std::abs(with_images.target_visible_fraction(t) - without.target_visible_fraction(t)), 1e-9);
    const sim::Image both = with_images.side_by_side(t);
    const sim::Image expected = sim::video_frame(seen, with_images.overview(t));
    EXPECT_EQ(both.width, expected.width);
    EXPECT_EQ(both.rgb, expected.rgb);
  }
  // The gripper closes on the cube: the camera sees it at the end.
  EXPECT_GT(with_images.target_visible_fraction(recorded.length() - 1), 0.2);
  EXPECT_THROW(with_images.camera_view(recorded.length()), std::out_of_range);
  EXPECT_THROW(without.overview(-1), std::out_of_range);
}

}  // namespace
}  // namespace lookat::view
