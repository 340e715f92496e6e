#include "sim/world.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <future>
#include <memory>
#include <random>
#include <set>
#include <thread>

#include "ik/ik_solver.h"
#include "robot/kinematics.h"
#include "sim/world_internals.h"

namespace lookat::sim {
namespace {

// Pixels that are clearly the green cube.
struct GreenBlob {
  int count = 0;
  double row = 0, col = 0;
};

GreenBlob find_green(const Image& image) {
  GreenBlob blob;
  for (int r = 0; r < image.height; ++r) {
    for (int c = 0; c < image.width; ++c) {
      const std::uint8_t* p = image.pixel(r, c);
      if (p[1] > 100 && p[1] > p[0] + 50 && p[1] > p[2] + 50) {
        ++blob.count;
        blob.row += r;
        blob.col += c;
      }
    }
  }
  if (blob.count) {
    blob.row /= blob.count;
    blob.col /= blob.count;
  }
  return blob;
}

TEST(World, UnknownTaskNamesTheValidOnes) {
  try {
    World w("stack_cups", robot::default_model());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pick_place, microwave"), std::string::npos) << e.what();
  }
  EXPECT_THROW(World("pick_place", robot::default_model(), WorldSettings{0, 96, false}), std::invalid_argument);
}

TEST(World, ResetIsDeterministic) {
  for (const std::string& task : task_names()) {
    World a(task, robot::default_model()), b(task, robot::default_model());
    a.reset(7);
    b.reset(7);
    EXPECT_EQ(a.configuration(), b.configuration()) << task;
    EXPECT_EQ(a.object_state(), b.object_state()) << task;
    EXPECT_EQ(a.render(View::ego).rgb, b.render(View::ego).rgb) << task;
    for (int i = 0; i < 20; ++i) {
      a.step(a.command());
      b.step(b.command());
    }
    EXPECT_EQ(a.configuration(), b.configuration()) << task;
    // A world reused after other episodes gives the same start.
    a.reset(8);
    a.reset(7);
    World c(task, robot::default_model());
    c.reset(7);
    EXPECT_EQ(a.object_state(), c.object_state()) << task;
    b.reset(8);
    EXPECT_NE(b.object_state(), c.object_state()) << task;
  }
}

TEST(World, HoldsItsPoseAndTracksCommands) {
  World w("pick_place", robot::default_model());
  w.reset(1);
  const robot::Config start = w.command();
  for (int i = 0; i < 50; ++i) w.step(start);
  EXPECT_LT((w.configuration() - start).head<robot::kSolveDim>().cwiseAbs().maxCoeff(), 2e-3);
  robot::Config moved = start;
  moved[2] += 0.2;
  moved[robot::kGripper] = 0.03;
  for (int i = 0; i < 50; ++i) w.step(moved);
  EXPECT_NEAR(w.configuration()[2], moved[2], 5e-3);
  EXPECT_NEAR(w.configuration()[robot::kGripper], 0.03, 2e-3);
  EXPECT_EQ(w.step_count(), 100);
}

TEST(World, StartsWithoutSuccessAndWithTheCameraLookingAway) {
  for (const std::string& task : task_names()) {
    World w(task, robot::default_model());
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
      w.reset(seed);
      EXPECT_FALSE(w.success()) << task << " seed " << seed;
      for (int i = 0; i < 25; ++i) w.step(w.command());
      EXPECT_FALSE(w.success()) << task << " seed " << seed;
    }
  }
  // The cube is nowhere in the first ego image: the viewpoint has to move.
  World w("pick_place", robot::default_model());
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    w.reset(seed);
    EXPECT_EQ(find_green(w.render(View::ego)).count, 0) << "seed " << seed;
  }
}

// Nothing moves the objects while the arms hold still. The microwave door used
// to be pushed open by its own housing at some placements (seed 1000015 opened
// it 0.22 rad, and policies "succeeded" 0.5 s into a rollout).
TEST(World, ObjectsStayPutWhileTheArmsHoldStill) {
  World w("microwave", robot::default_model());
  for (std::uint64_t seed : {1000015ULL, 1000000ULL, 1000001ULL, 7ULL}) {
    for (std::uint64_t k = 0; k < 10; ++k) {
      w.reset(seed + 1000 * k);
      const double door0 = w.object_state()[0];
      for (int i = 0; i < 25; ++i) w.step(w.command());
      EXPECT_NEAR(w.object_state()[0], door0, 0.005) << "seed " << seed + 1000 * k;
    }
  }
}

TEST(World, LookAtIkPutsTheVisualTargetInTheImageCentre) {
  // Aim the camera at the cube (visual target = TCP + offset) and look.
  World w("pick_place", robot::default_model());
  w.reset(3);
  const std::vector<double> o = w.object_state();
  const robot::Vec3 cube_top(o[0], o[1], o[2] + 0.025);  // the camera sees mostly the top face
  const robot::Kinematics k = robot::forward_kinematics(robot::default_model(), w.command());
  ik::Settings settings;
  settings.lookat_offset = cube_top - k.tcp.p_world;
  ik::Solver solver(robot::default_model(), settings);
  const robot::Vec3 p_v = cube_top + robot::Vec3(0.25, -0.1, 0.3);
  robot::Config q = w.command();
  for (int i = 0; i < 5; ++i) q = solver.solve(ik::LookAtTarget{k.tcp.p_world, k.tcp.R_world, p_v}, q).q;
  ASSERT_EQ(solver.solve(ik::LookAtTarget{k.tcp.p_world, k.tcp.R_world, p_v}, q).status, ik::Status::converged);
  for (int i = 0; i < 100; ++i) w.step(q);  // let the servos settle
  const Image image = w.render(View::ego);
  const GreenBlob blob = find_green(image);
  ASSERT_GT(blob.count, 20);
  EXPECT_NEAR(blob.row, image.height / 2.0, 4.0);
  EXPECT_NEAR(blob.col, image.width / 2.0, 4.0);
  // Not a blank image: the table, the cube and the background differ.
  int distinct = 0;
  for (size_t i = 3; i < image.rgb.size(); i += 3) distinct += image.rgb[i] != image.rgb[0];
  EXPECT_GT(distinct, image.width * image.height / 4);
  EXPECT_FALSE(w.gl_backend().empty());
}

// A replay (lookat visibility, lookat video) poses recorded states again: the
// posed world reports the same state and sees what the stepped one saw.
TEST(World, ARecordedStatePosedAgainIsTheSameState) {
  for (const std::string& task : task_names()) {
    World live(task, robot::default_model()), replay(task, robot::default_model());
    live.reset(7);
    robot::Config target = live.command();
    target[robot::kManipRail + 1] += 0.3;  // the gripper arm swings, and may push an object
    target[robot::kViewRail + 1] -= 1.0;   // the camera turns towards the table
    for (int i = 0; i < 60; ++i) live.step(target);
    const robot::Config c = live.configuration();
    const std::vector<double> objects = live.object_state();
    replay.reset(7);
    replay.set_pose(c, objects);
    EXPECT_LT((replay.configuration() - c).norm(), 1e-12) << task;
    const std::vector<double> posed = replay.object_state();
    ASSERT_EQ(posed.size(), objects.size());
    for (size_t i = 0; i < posed.size(); ++i) EXPECT_NEAR(posed[i], objects[i], 1e-9) << task << " " << i;
    for (View v : {View::ego, View::overview}) {
      EXPECT_NEAR(replay.target_visible_fraction(v), live.target_visible_fraction(v), 0.02) << task << " " << view_name(v);
    }
  }
  EXPECT_THROW(World("pick_place", robot::default_model()).set_pose(robot::default_model().home, {1.0, 2.0}), std::invalid_argument);
}

// The renderer leaves out geoms wholly outside the camera's view; that must
// change no pixel of any camera's image and no target share, in poses where
// it does leave some out.
TEST(World, ViewCullingChangesNoPixel) {
  for (const std::string& task : task_names()) {
    World culled(task, robot::default_model()), full(task, robot::default_model());
    WorldInternals::set_view_culling(full, false);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> jitter(-0.5, 0.5);
    int frames = 0, frames_culled = 0;
    for (std::uint64_t seed = 0; seed < 6; ++seed) {
      culled.reset(seed);
      robot::Config c = culled.command();
      c[robot::kViewRail + 1] -= 1.0;  // the camera towards the table, as the tasks turn it
      for (int i = 1; i < robot::kSolveDim; ++i) {
        if (i != robot::kViewRail) c[i] += jitter(rng);
      }
      const std::vector<double> objects = culled.object_state();
      culled.set_pose(c, objects);
      full.reset(seed);
      full.set_pose(c, objects);
      for (View v : {View::ego, View::wrist, View::overview, View::top}) {
        const Image a = culled.render(v), b = full.render(v);
        frames_culled += WorldInternals::geoms_culled_last_frame(culled) > 0;
        EXPECT_EQ(WorldInternals::geoms_culled_last_frame(full), 0);
        ASSERT_EQ(a.rgb, b.rgb) << task << " seed " << seed << " " << view_name(v);
        EXPECT_EQ(culled.target_visible_fraction(v), full.target_visible_fraction(v)) << task << " " << view_name(v);
        ++frames;
      }
    }
    EXPECT_GT(frames_culled, frames / 4) << task;  // the test would pass vacuously without culling
  }
}

TEST(World, CamerasAreNamedAsUsersTypeThem) {
  EXPECT_EQ(view_names(), (std::vector<std::string>{"ego", "wrist", "static:overview", "static:top"}));
  EXPECT_EQ(parse_view("overview"), View::overview);  // a fixed camera's bare name too
  EXPECT_EQ(parse_view("static:top"), View::top);
  try {
    parse_view("static:ego");
    FAIL() << "static:ego accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ego, wrist, static:overview, static:top"), std::string::npos) << e.what();
  }
}

TEST(World, OverviewRendersAtAnySize) {
  World w("microwave", robot::default_model());
  w.reset(1);
  const Image image = w.render(View::overview, 64, 48);
  EXPECT_EQ(image.width, 64);
  EXPECT_EQ(image.height, 48);
  ASSERT_EQ(image.rgb.size(), 64u * 48u * 3u);
  // The scene, not a blank or one-colour picture: many colours, bright and dark parts.
  std::set<int> colours;
  long bright = 0, dark = 0;
  for (size_t i = 0; i < image.rgb.size(); i += 3) {
    const int r = image.rgb[i], g = image.rgb[i + 1], b = image.rgb[i + 2];
    colours.insert(r << 16 | g << 8 | b);
    bright += r + g + b > 3 * 128;
    dark += r + g + b < 3 * 64;
  }
  EXPECT_GT(colours.size(), 50u);
  EXPECT_GT(bright, 64 * 48 / 20);
  EXPECT_LT(dark, 64 * 48 * 19 / 20);
  // The same view at another size shows the same scene: their mean colours agree.
  const Image large = w.render(View::overview, 128, 96);
  const auto mean = [](const Image& im) {
    double sum = 0;
    for (std::uint8_t v : im.rgb) sum += v;
    return sum / static_cast<double>(im.rgb.size());
  };
  EXPECT_NEAR(mean(image), mean(large), 8.0);
  EXPECT_THROW(w.render(View::overview, 4000, 10), std::invalid_argument);
}

TEST(World, NoOpenGlGivesAClearError) {
  ::setenv("LOOKAT_GL", "none", 1);
  World w("pick_place", robot::default_model());
  try {
    w.render(View::ego);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no OpenGL"), std::string::npos) << e.what();
  }
  ::unsetenv("LOOKAT_GL");
  // Simulation itself needs no GL.
  w.step(w.command());
  EXPECT_EQ(w.step_count(), 1);
}

// A world is built from the model it is given: the scene's camera mount and
// so what the ego camera sees change with the model's camera offset.
TEST(World, IsBuiltFromTheRobotItIsGiven) {
  robot::RobotModel shifted = robot::default_model();
  shifted.p_flange_cam += robot::Vec3(0.0, 0.05, 0.03);
  World standard("pick_place", robot::default_model(), {48, 48, false});
  World other("pick_place", shifted, {48, 48, false});
  EXPECT_EQ(&other.model(), &shifted);
  EXPECT_NE(standard.scene_xml(), other.scene_xml());
  standard.reset(2);
  other.reset(2);
  EXPECT_EQ(standard.configuration(), other.configuration());  // the same joints ...
  const Image a = standard.render(View::ego), b = other.render(View::ego);
  ASSERT_EQ(a.rgb.size(), b.rgb.size());
  long differing = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) differing += a.rgb[i] != b.rgb[i];
  EXPECT_GT(differing, static_cast<long>(a.rgb.size() / 10));  // ... another picture
}

// A world whose GL context is still current on the thread that rendered it
// can be destroyed on another (EGL refuses to make it current there): no
// throw from the destructor, and rendering goes on working.
TEST(World, IsDestroyedOnAnotherThreadThanTheOneThatRendered) {
  std::unique_ptr<World> world;
  std::promise<void> rendered, may_exit;
  std::thread renderer([&] {
    world = std::make_unique<World>("pick_place", robot::default_model(), WorldSettings{32, 32, false});
    world->reset(0);
    world->render(View::ego);
    rendered.set_value();
    may_exit.get_future().wait();  // keeps its context current meanwhile
  });
  rendered.get_future().wait();
  world.reset();
  World here("pick_place", robot::default_model(), {32, 32, false});
  here.reset(0);
  EXPECT_GT(find_green(here.render(View::overview, 64, 48)).count, 0);
  may_exit.set_value();
  renderer.join();
}

}  // namespace
}  // namespace lookat::sim
