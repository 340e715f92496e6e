// The observation contract against a live world: what each mode lets the
// policy know about the cube when the camera does not look at it.
#include "observation/observation.h"

#include <gtest/gtest.h>

#include "robot/kinematics.h"
#include "sim/world.h"

namespace lookat::observation {
namespace {


struct Seen {
  Observation image, privileged, visible;
  std::vector<double> objects, keypoints;
};

// Resets pick_place with `seed`, drives the viewpoint arm to `view` and lets it settle.
Seen observe_after(std::uint64_t seed, const robot::Config& view) {
  sim::World world("pick_place", robot::default_model(), {48, 48, false});
  world.reset(seed);
  for (int i = 0; i < 150; ++i) world.step(view);
  const sim::Image ego = world.render(sim::View::ego);
  const robot::Config q = world.configuration();
  const std::vector<double> objects = world.object_state();
  const std::vector<double> keypoints = world.visible_state();
  const spaces::Space& space = spaces::by_name("L_E");
  const Frame frame{q, objects, ego.rgb, keypoints};
  return {observe(ObsMode::image, space, robot::default_model(), frame),
          observe(ObsMode::privileged, space, robot::default_model(), frame),
          observe(ObsMode::visible, space, robot::default_model(), frame), objects, keypoints};
}

robot::Config looking(double j2, double j4, double j6) {
  robot::Config c = robot::default_model().home;
  c[10] = j2;  // viewpoint J2, J4, J6
  c[12] = j4;
  c[14] = j6;
  return c;
}

// How many of the keypoints the camera sees (every 4th number is a flag).
int seen(const std::vector<double>& keypoints) {
  int n = 0;
  for (size_t i = 3; i < keypoints.size(); i += 4) n += keypoints[i] != 0;
  return n;
}

TEST(Observation, ACameraTurnedAwayCarriesNoTraceOfTheCubeWhilePrivilegedStateDoes) {
  const robot::Config up = looking(-1.0, 1.0, -1.0);
  ASSERT_GT(robot::forward_kinematics(robot::default_model(), up).camera.R_world.col(2).z(), 0.95);  // at the ceiling
  const Seen a = observe_after(1, up), b = observe_after(2, up);
  ASSERT_NE(a.objects, b.objects);  // the cube starts elsewhere
  EXPECT_EQ(a.image.rgb, b.image.rgb);
  // The robot's own state: the same to rounding (the solver's contact order
  // differs with the cube's position by a few ulps, not by its millimetres).
  EXPECT_LT((a.image.state - b.image.state).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NE(a.privileged.state, b.privileged.state);
  EXPECT_TRUE(a.privileged.rgb.empty());
  EXPECT_EQ(a.privileged.state.size(), a.image.state.size() + static_cast<long>(a.objects.size()));
  // Visible: the keypoints are all unseen, so all zeros, whatever the cube's place.
  ASSERT_EQ(a.keypoints.size(), 24u);  // 6 keypoints (cube centre, 4 top corners, goal) x 4
  EXPECT_EQ(a.keypoints, std::vector<double>(24, 0.0));
  EXPECT_EQ(b.keypoints, a.keypoints);
  EXPECT_EQ(a.visible.state.size(), a.image.state.size() + 24);
  EXPECT_TRUE(a.visible.rgb.empty());
  // Looking at the table (its home pose), the same two seeds do look different.
  const Seen c = observe_after(1, robot::default_model().home), d = observe_after(2, robot::default_model().home);
  EXPECT_NE(c.image.rgb, d.image.rgb);
  EXPECT_GE(seen(c.keypoints), 5);  // cube and goal in view
  EXPECT_GE(seen(d.keypoints), 5);
  EXPECT_NE(c.visible.state, d.visible.state);
}

TEST(Observation, VisibleModeWithoutKeypointsIsAnError) {
  const robot::Config q = robot::default_model().home;
  const std::vector<double> objects(10, 0.0);
  EXPECT_THROW(state_vector(ObsMode::visible, spaces::by_name("C"), robot::default_model(), {q, objects, {}}),
               std::invalid_argument);
}

TEST(Observation, ImageModeWithoutAnImageIsAnError) {
  const robot::Config q = robot::default_model().home;
  const std::vector<double> objects(10, 0.0);
  EXPECT_THROW(observe(ObsMode::image, spaces::by_name("C"), robot::default_model(), {q, objects, {}}),
               std::invalid_argument);
  EXPECT_EQ(state_vector(ObsMode::image, spaces::by_name("C"), robot::default_model(), {q, objects, {}}).size(), 17);
}

TEST(Observation, ASpaceMustSuitTheCameraItSeesThrough) {
  const auto& look_at = spaces::by_name("L_E");
  const auto& gripper_only = spaces::by_name("M_E");
  EXPECT_NO_THROW(check_camera(ObsMode::image, look_at, "ego"));
  EXPECT_NO_THROW(check_camera(ObsMode::visible, gripper_only, "static:overview"));
  EXPECT_NO_THROW(check_camera(ObsMode::image, spaces::by_name("M_C"), "wrist"));
  // Privileged state sees no camera: any pair will do.
  EXPECT_NO_THROW(check_camera(ObsMode::privileged, look_at, "static:overview"));
  EXPECT_NO_THROW(check_camera(ObsMode::privileged, gripper_only, "ego"));
  try {
    check_camera(ObsMode::image, look_at, "static:overview");
    FAIL() << "look_at with a fixed camera was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("M_C or M_E"), std::string::npos) << e.what();
  }
  try {
    check_camera(ObsMode::visible, gripper_only, "ego");
    FAIL() << "gripper_only with the ego camera was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--camera"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lookat::observation
