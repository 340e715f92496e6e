#include "expert/expert.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "spaces/spaces.h"

namespace lookat::expert {
namespace {

TEST(Expert, SucceedsOnAHandfulOfSeedsPerTask) {
  for (const std::string& task : sim::task_names()) {
    sim::World world(task, robot::default_model());
    Expert expert(world.model());
    for (std::uint64_t seed = 100; seed < 104; ++seed) {
      const data::Episode e = record_episode(world, expert, seed, false);
      EXPECT_TRUE(e.success) << task << " seed " << seed;
      EXPECT_LT(e.length(), world.episode_limit()) << task;
      EXPECT_EQ(e.actions.size(), e.qpos.size());
      EXPECT_EQ(e.object.size(), e.qpos.size());
      EXPECT_EQ(expert.ik_failures(), 0) << task << " seed " << seed;
      for (const auto& a : e.actions) EXPECT_TRUE(robot::within_limits(robot::default_model(), a));
    }
  }
}

// The camera's rotation, in each representation of the end-effector spaces,
// moves without a jump through the expert's demonstrations: given in the
// world frame it sat at each representation's wrap (the viewpoint arm faces
// the gripper arm: a yaw near pi, a quaternion's w near 0, an angle near pi)
// and jumped by the representation's whole range in every pick_place
// demonstration; in its arm's mount frame it does not.
TEST(Expert, CameraRotationMovesWithoutJumpsInEveryRepresentation) {
  const robot::RobotModel& model = robot::default_model();
  for (const std::string task : {"pick_place", "microwave"}) {
    sim::World world(task, model);
    Expert expert(world.model());
    for (std::uint64_t seed = 100; seed < 103; ++seed) {
      const data::Episode e = record_episode(world, expert, seed, false);
      for (const char* name : {"E_E", "E_Q", "E_AA"}) {
        const spaces::Space& space = spaces::by_name(name);
        const spaces::Bounds b = spaces::bounds(space, model);
        const int dim = space.rotation == spaces::Rotation::euler ? 3 : 4;
        const int camera = space.dim - 1 - dim;  // the camera's rotation comes just before g
        Eigen::VectorXd before = spaces::encode(space, model, e.qpos.front());
        double worst = 0;
        for (const robot::Config& q : e.qpos) {
          const Eigen::VectorXd x = spaces::encode(space, model, q);
          for (int k = camera; k < camera + dim; ++k) {
            worst = std::max(worst, std::abs(x[k] - before[k]) / (b.upper[k] - b.lower[k]));
          }
          before = x;
        }
        EXPECT_LT(worst, 0.1) << task << " seed " << seed << " " << name;
      }
    }
  }
}

TEST(Expert, MovesTheCameraAndVariesBetweenEpisodes) {
  sim::World world("pick_place", robot::default_model());
  Expert expert(world.model());
  const data::Episode a = record_episode(world, expert, 5, false);
  const data::Episode b = record_episode(world, expert, 6, false);
  // The viewpoint arm moves (J1 of the viewpoint arm leaves its parked angle).
  double view_travel = 0;
  for (size_t t = 1; t < a.actions.size(); ++t) {
    view_travel += (a.actions[t] - a.actions[t - 1]).segment<robot::kArmDofs>(robot::kViewRail).norm();
  }
  EXPECT_GT(view_travel, 1.0);
  EXPECT_NE(a.length(), b.length());
  // Same seed, same episode.
  const data::Episode again = record_episode(world, expert, 5, false);
  EXPECT_EQ(again.actions, a.actions);
}

TEST(Expert, AParkedViewpointStaysParkedWhileTheGripperArmDoesTheTask) {
  sim::World world("occluded_pick", robot::default_model());
  Settings settings;
  settings.park_viewpoint = true;
  Expert expert(world.model(), settings);
  for (std::uint64_t seed : {40, 41}) {
    const data::Episode e = record_episode(world, expert, seed, false);
    EXPECT_TRUE(e.success) << "seed " << seed;
    EXPECT_EQ(expert.ik_failures(), 0) << "seed " << seed;
    for (const auto& a : e.actions) {
      EXPECT_EQ(a.segment<robot::kArmDofs>(robot::kViewRail), e.actions.front().segment<robot::kArmDofs>(robot::kViewRail));
    }
  }
}

TEST(Expert, CommandsRespectTheJointSpeedLimit) {
  sim::World world("microwave", robot::default_model());
  Expert expert(world.model());
  const data::Episode e = record_episode(world, expert, 9, false);
  const double max_step = expert.settings().max_joint_speed / sim::kControlHz;
  for (size_t t = 1; t < e.actions.size(); ++t) {
    const robot::Config d = e.actions[t] - e.actions[t - 1];
    for (int j = 0; j < robot::kSolveDim; ++j) EXPECT_LE(std::abs(d[j]), max_step + 1e-12);
  }
}

TEST(Expert, ReadsTheObjectStateByLabelAndNamesAMissingOne) {
  sim::World world("pick_place", robot::default_model());
  world.reset(3);
  const ObjectState o(world);
  const std::vector<double> raw = world.object_state();
  EXPECT_EQ(o.point("cube"), Vec3(raw[0], raw[1], raw[2]));
  EXPECT_EQ(o["goal.y"], raw[8]);
  try {
    (void)o["door.angle"];
    FAIL() << "a label pick_place does not have was read";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("'door.angle'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cube.qz"), std::string::npos) << e.what();
  }
}

TEST(Expert, RefusesAWorldOfAnotherRobotModel) {
  sim::World world("pick_place", robot::default_model());
  const robot::RobotModel other = robot::default_model();  // equal, but not the model the world was built on
  Expert expert(other);
  EXPECT_THROW(expert.begin(world, 1), std::invalid_argument);
}

// The expert's viewpoint rule on the live scene (lookat eval --viewpoint
// expert) keeps to the path the expert's camera takes in its demonstrations,
// phase by phase: it sets off from the parked pose, makes the glance and the
// reach at the plan's pace and moves on towards the place view once the cube
// rises. The demonstrations draw the vantage point from ranges whose middle
// the rule takes, so the two part by at most about 0.2 m (pick_place: the
// azimuth alone spans 1.2 rad at 0.26 m). A rule that jumps to a phase's
// point at once (as the first one did: to the survey point at reset, to the
// vantage point at the end of the glance) is 0.38-0.44 m away there.
TEST(ViewpointController, KeepsToTheDemonstrationsCameraPathThroughEveryPhase) {
  const robot::RobotModel& model = robot::default_model();
  for (const std::string task : {"pick_place", "microwave"}) {
    sim::World world(task, model);
    Expert expert(world.model());
    for (std::uint64_t seed = 100; seed < 104; ++seed) {
      const data::Episode e = record_episode(world, expert, seed, false);
      ASSERT_TRUE(e.success) << task << " seed " << seed;
      world.reset(seed);
      ViewpointController rule(world);
      double worst = 0, fastest = 0, demo_fastest = 0;
      Vec3 before = rule.camera_position(world, 0.0);
      Vec3 demo_before = robot::forward_kinematics(model, e.qpos.front()).camera.p_world;
      for (int t = 0; t < e.length(); ++t) {
        world.set_pose(e.qpos[t], e.object[t]);
        const Vec3 demo = robot::forward_kinematics(model, e.qpos[t]).camera.p_world;
        const Vec3 ruled = rule.camera_position(world, t / sim::kControlHz);
        worst = std::max(worst, (ruled - demo).norm());
        fastest = std::max(fastest, (ruled - before).norm() * sim::kControlHz);
        demo_fastest = std::max(demo_fastest, (demo - demo_before).norm() * sim::kControlHz);
        before = ruled;
        demo_before = demo;
      }
      EXPECT_LT(worst, 0.22) << task << " seed " << seed;
      // No faster than the demonstration's own camera (0.5-0.9 m/s at its
      // fastest; the first rule's jumps came to 20 m/s).
      EXPECT_LT(fastest, 1.1 * demo_fastest) << task << " seed " << seed << ": m/s";
    }
  }
}

}  // namespace
}  // namespace lookat::expert
