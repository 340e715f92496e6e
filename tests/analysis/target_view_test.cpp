// occluded_pick's promises, measured with the renderer's segmentation on
// expert demonstrations, and lookat visibility's summary.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>

#include "analysis/target_view.h"
#include "expert/expert.h"
#include "support/dataset_file.h"
#include "support/temp_dir.h"

namespace lookat::analysis {
namespace {

struct Demos {
  testing::TempDir dir;
  std::filesystem::path file;
  std::vector<data::Episode> episodes;
};

// Three expert demonstrations of a task, as a dataset file.
const Demos& demos(const std::string& task) {
  static std::map<std::string, std::unique_ptr<Demos>> cache;
  auto& d = cache[task];
  if (!d) {
    d = std::make_unique<Demos>();
    sim::World world(task, robot::default_model());
    expert::Expert expert(world.model());
    for (std::uint64_t seed : {300, 301, 302}) d->episodes.push_back(expert::record_episode(world, expert, seed, false));
    d->file = testing::write_dataset(d->dir.path(), task, d->episodes, world.object_labels(), task);
  }
  return *d;
}

double hidden_share(const EpisodeVisibility& e) { return 1.0 - e.target.in_view_share(); }

TEST(OccludedPick, FixedViewsAndTheParkedCameraMostlyDoNotSeeTheCube) {
  for (const std::string camera : {"static:overview", "parked"}) {
    const DatasetVisibility v = measure_visibility(demos("occluded_pick").file, parse_replay_camera(camera),
                                                   robot::default_model());
    ASSERT_EQ(v.episodes.size(), 3u);
    for (const auto& e : v.episodes) EXPECT_GE(hidden_share(e), 0.5) << camera << " seed " << e.seed;
  }
}

TEST(OccludedPick, TheExpertsCameraSeesTheCubeAndWatchesTheGrasp) {
  const Demos& d = demos("occluded_pick");
  const DatasetVisibility v = measure_visibility(d.file, parse_replay_camera("ego"), robot::default_model());
  for (size_t i = 0; i < v.episodes.size(); ++i) {
    const EpisodeVisibility& e = v.episodes[i];
    EXPECT_TRUE(d.episodes[i].success) << "seed " << e.seed;
    EXPECT_GE(e.target.in_view_share(), 0.8) << "seed " << e.seed;
    // The second before the gripper starts to close: at least half the cube in view at every step.
    const auto& actions = d.episodes[i].actions;
    size_t close = 1;
    while (close < actions.size() && actions[close][robot::kGripper] >= actions[close - 1][robot::kGripper]) ++close;
    ASSERT_LT(close, actions.size()) << "the gripper never closes, seed " << e.seed;
    ASSERT_GE(close, 50u);
    const double worst = *std::min_element(e.fractions.begin() + (close - 50), e.fractions.begin() + close);
    EXPECT_GE(worst, 0.5) << "seed " << e.seed << ", grasp at step " << close;
  }
}

TEST(OccludedPick, MovingTheCameraIsWhatShowsTheCube) {
  // pick_place's cube is in the overview's sight; occluded_pick's is behind the screen.
  const ReplayCamera overview = parse_replay_camera("static:overview");
  const double open = measure_visibility(demos("pick_place").file, overview, robot::default_model()).visible_fraction();
  const double screened =
      measure_visibility(demos("occluded_pick").file, overview, robot::default_model()).visible_fraction();
  EXPECT_GT(open, 0.8);
  EXPECT_LT(screened, 0.5);
}

TEST(Visibility, SummaryFollowsItsSchemaAndCountsFrames) {
  const Demos& d = demos("occluded_pick");
  const DatasetVisibility v = measure_visibility(d.file, parse_replay_camera("ego"), robot::default_model());
  long frames = 0;
  for (const auto& e : d.episodes) frames += e.length();
  EXPECT_EQ(v.frames(), frames);
  const nlohmann::json j = nlohmann::json::parse(v.to_json());
  EXPECT_EQ(j["camera"], "ego");
  EXPECT_EQ(j["frames"], frames);
  EXPECT_DOUBLE_EQ(j["visible_fraction"].get<double>(), v.visible_fraction());
  // The parked camera looks past the table at the start; the ego too, before it moves.
  EXPECT_DOUBLE_EQ(j["first_frame_visible_fraction"].get<double>(), 0.0);
  ASSERT_EQ(j["per_episode"].size(), 3u);
  EXPECT_EQ(j["per_episode"][0]["seed"], 300);
  EXPECT_THROW(parse_replay_camera("fisheye"), std::invalid_argument);
  EXPECT_EQ(replay_camera_name(parse_replay_camera("overview")), "static:overview");
}

}  // namespace
}  // namespace lookat::analysis
