// The environment: an expert's demonstration replayed as actions of a space
// does the task and ends the episode; observations are the contract's; bad
// actions and misuse are named.
#include "env/env.h"

#include <gtest/gtest.h>

#include <cmath>

#include "env/vector_env.h"
#include "expert/expert.h"

namespace lookat::env {
namespace {

EnvOptions options(const std::string& task, const char* space, observation::ObsMode obs) {
  EnvOptions o;
  o.task = task;
  o.model = &robot::default_model();
  o.space = &spaces::by_name(space);
  o.obs = obs;
  o.image_size = 32;
  return o;
}

TEST(Env, AnExpertsActionsThroughTheSpaceDoTheTaskAndEndTheEpisode) {
  sim::World world("pick_place", robot::default_model());
  expert::Expert expert(world.model());
  const data::Episode demo = expert::record_episode(world, expert, 77, false);
  ASSERT_TRUE(demo.success);
  Env env(options("pick_place", "L_E", observation::ObsMode::privileged));
  const EnvStep first = env.reset(demo.seed);
  EXPECT_EQ(first.steps, 0);
  EXPECT_EQ(first.observation.state.size(), env.state_dim());
  EXPECT_TRUE(std::isnan(first.target_visible_fraction));  // privileged: no camera
  // The state is the contract's: the robot in L_E, then the objects.
  const Eigen::VectorXd expected = observation::state_vector(observation::ObsMode::privileged, spaces::by_name("L_E"),
                                                              robot::default_model(),
                                                              {env.world().configuration(), env.world().object_state(), {}});
  EXPECT_EQ(first.observation.state, expected);
  EnvStep last;
  for (const robot::Config& action : demo.actions) {
    last = env.step(spaces::encode(spaces::by_name("L_E"), robot::default_model(), action));
    if (last.terminated || last.truncated) break;
  }
  EXPECT_TRUE(last.terminated);
  EXPECT_TRUE(last.success);
  EXPECT_EQ(last.reward, 1.0);
  EXPECT_FALSE(last.truncated);
  EXPECT_LE(last.steps, demo.length());
  EXPECT_THROW(env.step(Eigen::VectorXd::Zero(10)), std::logic_error);  // the episode has ended
}

TEST(Env, ImagesComeFromItsCameraAndTruncationComesAtMaxSteps) {
  EnvOptions o = options("pick_place", "L_E", observation::ObsMode::image);
  o.max_steps = 6;
  o.frame_stride = 2;
  Env env(o);
  const EnvStep start = env.reset(3);
  ASSERT_EQ(start.observation.rgb.size(), 32u * 32u * 3u);
  EXPECT_FALSE(std::isnan(start.target_visible_fraction));
  const Eigen::VectorXd hold = spaces::encode(*o.space, robot::default_model(), env.world().command());
  EnvStep s = env.step(hold);
  EXPECT_EQ(s.steps, 2);  // one action: frame_stride control steps
  s = env.step(hold);
  EXPECT_FALSE(s.truncated);
  s = env.step(hold);
  EXPECT_EQ(s.steps, 6);
  EXPECT_TRUE(s.truncated);
  EXPECT_FALSE(s.terminated);
  // The same seed, the same first observation.
  Env again(o);
  EXPECT_EQ(again.reset(3).observation.rgb, start.observation.rgb);
}

TEST(Env, BadOptionsAndActionsAreNamed) {
  EnvOptions o = options("pick_place", "L_E", observation::ObsMode::image);
  Env env(o);
  EXPECT_THROW(env.step(Eigen::VectorXd::Zero(10)), std::logic_error);  // before reset
  env.reset(1);
  try {
    env.step(Eigen::VectorXd::Zero(7));
    FAIL() << "a 7-number action of L_E was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("has 10 numbers, got 7"), std::string::npos) << e.what();
  }
  EnvOptions fixed = o;
  fixed.camera = sim::View::overview;  // L_E moves the camera arm: it needs the ego camera
  EXPECT_THROW(Env{fixed}, std::invalid_argument);
  fixed.space = &spaces::by_name("M_E");
  EXPECT_NO_THROW(Env{fixed});
  EnvOptions no_robot = o;
  no_robot.model = nullptr;
  EXPECT_THROW(Env{no_robot}, std::invalid_argument);
  EnvOptions bad_task = o;
  bad_task.task = "stack_cups";
  EXPECT_THROW(Env{bad_task}, std::invalid_argument);
}

TEST(VectorEnv, StepsAsItsEnvironmentsDoOnAnyThreadsAndRestartsEndedEpisodes) {
  EnvOptions o = options("microwave", "L_E", observation::ObsMode::image);
  o.max_steps = 2;
  std::vector<std::vector<EnvStep>> runs;
  for (int threads : {1, 3}) {
    VectorEnv v(o, 3, threads);
    std::vector<EnvStep> steps = v.reset({20, 21, 22});
    std::vector<Eigen::VectorXd> hold;
    for (const EnvStep& s : steps) hold.push_back(s.observation.state);
    steps = v.step(hold);
    steps = v.step(hold);  // truncated now (2 control steps)
    for (const EnvStep& s : steps) EXPECT_TRUE(s.truncated);
    steps = v.step(hold);  // restarted, with seed + num_envs
    EXPECT_EQ(v.seeds(), (std::vector<std::uint64_t>{23, 24, 25}));
    for (const EnvStep& s : steps) EXPECT_EQ(s.steps, 0);
    runs.push_back(steps);
  }
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(runs[0][i].observation.rgb, runs[1][i].observation.rgb);
  Env single(o);
  EXPECT_EQ(single.reset(24).observation.rgb, runs[0][1].observation.rgb);
  VectorEnv v(o, 2);
  EXPECT_THROW(v.step({Eigen::VectorXd::Zero(10), Eigen::VectorXd::Zero(10)}), std::logic_error);  // before reset
  EXPECT_THROW(v.reset({1}), std::invalid_argument);
}

}  // namespace
}  // namespace lookat::env
