#include "eval/evaluate.h"

#include <gtest/gtest.h>

#include "support/dataset_file.h"
#include "support/temp_dir.h"
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "data/dataset.h"
#include "data/provenance.h"
#include "eval/rollouts.h"
#include "expert/expert.h"
#include "policy/policy.h"

namespace lookat::eval {
namespace {

namespace fs = std::filesystem;

// A scripted "policy": the expert's commands, encoded into a space and
// executed back through that space's inverse, must still do the task.
TEST(Execute, ExpertActionsReplayedThroughEverySpaceSucceed) {
  for (const std::string& task : sim::task_names()) {
    sim::World world(task, robot::default_model());
    expert::Expert expert(world.model());
    const data::Episode demo = expert::record_episode(world, expert, 77, false);
    ASSERT_TRUE(demo.success) << task;
    ik::Solver solver(robot::default_model());
    for (const spaces::Space& space : spaces::all()) {
      world.reset(demo.seed);
      int failures = 0;
      for (const robot::Config& action : demo.actions) {
        failures += !execute(space, solver, spaces::encode(space, robot::default_model(), action), world);
        if (world.success()) break;
      }
      EXPECT_TRUE(world.success()) << task << " through " << space.name;
      EXPECT_LE(failures, 2) << task << " through " << space.name;
    }
  }
}

// The same at the policy's clock: only every 5th command, each reached over 5
// control steps by interpolation, as a policy with frame_stride 5 acts.
TEST(Execute, EveryFifthExpertActionOverFiveStepsSucceeds) {
  constexpr int kStride = 5;
  for (const std::string& task : sim::task_names()) {
    sim::World world(task, robot::default_model());
    expert::Expert expert(world.model());
    const data::Episode demo = expert::record_episode(world, expert, 78, false);
    ASSERT_TRUE(demo.success) << task;
    ik::Solver solver(robot::default_model());
    for (const std::string space_name : {"C", "L_E"}) {
      const spaces::Space& space = spaces::by_name(space_name);
      world.reset(demo.seed);
      for (size_t t = kStride - 1; t < demo.actions.size() && !world.success(); t += kStride) {
        execute(space, solver, spaces::encode(space, robot::default_model(), demo.actions[t]), world, kStride);
      }
      EXPECT_TRUE(world.success()) << task << " through " << space.name;
    }
  }
}

TEST(PlanMove, InterpolatesLinearlyToTheDecodedAction) {
  const spaces::Space& space = spaces::by_name("C");
  ik::Solver solver(robot::default_model());
  const robot::Config from = robot::default_model().home;
  robot::Config to = from;
  to[robot::kManipRail] += 0.1;
  to[robot::kGripper] = 0.0;
  const Move m = plan_move(space, solver, spaces::encode(space, robot::default_model(), to), from, 4);
  ASSERT_EQ(m.commands.size(), 4u);
  EXPECT_TRUE(m.converged);
  EXPECT_NEAR(m.commands[0][robot::kManipRail], from[robot::kManipRail] + 0.025, 1e-12);
  EXPECT_NEAR(m.commands[1][robot::kGripper], from[robot::kGripper] / 2, 1e-12);
  EXPECT_EQ(m.commands[3], to);
  EXPECT_THROW(plan_move(space, solver, spaces::encode(space, robot::default_model(), to), from, 0),
               std::invalid_argument);
}

TEST(PlanMove, AHeldViewpointKeepsItsJointsInEverySpace) {
  ik::Solver solver(robot::default_model());
  const robot::RobotModel& model = robot::default_model();
  const robot::Config from = model.home;
  robot::Config to = from;
  to[robot::kManipRail] += 0.05;
  to[3] += 0.2;
  to[robot::kViewRail] -= 0.1;  // the action would move the camera arm too
  to[12] += 0.3;
  const int view = robot::arm_offset(robot::Arm::viewpoint);
  for (const char* name : {"C", "E_E", "L_E", "L_Q"}) {
    const spaces::Space& space = spaces::by_name(name);
    const Move m = plan_move(space, solver, spaces::encode(space, model, to), from, 5, /*hold_viewpoint=*/true);
    EXPECT_TRUE(m.converged) << name;
    for (const robot::Config& q : m.commands) {
      EXPECT_EQ(q.segment<robot::kArmDofs>(view), from.segment<robot::kArmDofs>(view)) << name;
    }
    // The gripper arm still goes where the action sends the TCP.
    const robot::Kinematics reached = robot::forward_kinematics(model, m.commands.back());
    EXPECT_LT((reached.tcp.p_world - robot::forward_kinematics(model, to).tcp.p_world).norm(), 1e-4) << name;
  }
}

TEST(Ablation, ParsesViewpointsAndImagesAndNamesBadForms) {
  EXPECT_EQ(parse_viewpoint("follow").mode, ViewpointMode::follow);
  EXPECT_EQ(parse_viewpoint("expert").mode, ViewpointMode::expert);
  const Viewpoint v = parse_viewpoint("hold-after:2.5");
  EXPECT_EQ(v.mode, ViewpointMode::hold);
  EXPECT_DOUBLE_EQ(v.hold_after_s, 2.5);
  EXPECT_EQ(to_string(v), "hold-after:2.5");
  EXPECT_EQ(eval_folder_name("epoch_12", {v, ImageContent::seen}), "epoch_12-hold-after-2.5s");
  EXPECT_EQ(eval_folder_name("latest", {parse_viewpoint("follow"), ImageContent::seen}), "latest");
  EXPECT_EQ(eval_folder_name("epoch_3", {parse_viewpoint("expert"), ImageContent::seen}), "epoch_3-expert-viewpoint");
  EXPECT_EQ(eval_folder_name("epoch_3", {{}, parse_image_content("black")}), "epoch_3-black-image");
  EXPECT_EQ(eval_folder_name("epoch_3", {{}, parse_image_content("other-rollout")}), "epoch_3-other-image");
  for (const char* name : {"seen", "black", "other-rollout"}) EXPECT_EQ(to_string(parse_image_content(name)), name);
  EXPECT_TRUE(Ablation{}.none());
  // A held folder's name gives its T back; no other name does.
  EXPECT_DOUBLE_EQ(hold_after_of_folder_name(eval_folder_name("epoch_12", {v, ImageContent::seen})), 2.5);
  for (const char* other : {"epoch_12", "epoch_12-hold-after-0s", "epoch_3-expert-viewpoint", "epoch_3-hold-after-xs"}) {
    EXPECT_EQ(hold_after_of_folder_name(other), 0.0) << other;
  }
  for (const char* bad : {"hold", "hold-after:", "hold-after:-1", "hold-after:2s", "hold-after:nan", "freeze"}) {
    EXPECT_THROW(parse_viewpoint(bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW(parse_image_content("noise"), std::invalid_argument);
}

// A scripted actor in the C space with image observations: it replays the
// expert's demonstration of its rollout's seed, one action per answer, and
// keeps the image it was shown with each answer. Its rollouts succeed
// whatever it is shown, so an ablation's effect on its inputs can be checked
// apart from its effect on success.
struct ReplayActor {
  static constexpr int kStride = 5;
  std::map<std::uint64_t, data::Episode> demos;
  std::mutex mutex;
  std::map<std::pair<std::uint64_t, int>, std::vector<std::uint8_t>> shown;  // (seed, answer) -> image

  explicit ReplayActor(const std::string& task, const std::vector<std::uint64_t>& seeds) {
    sim::World world(task, robot::default_model());
    expert::Expert expert(world.model());
    for (std::uint64_t seed : seeds) demos[seed] = expert::record_episode(world, expert, seed, false);
  }
  Actor actor(const std::string& task) {
    Actor a;
    a.task = task;
    a.space = &spaces::by_name("C");
    a.obs = observation::ObsMode::image;
    a.image_width = a.image_height = 32;
    a.n_obs_steps = 1;
    a.frame_stride = kStride;
    a.act = [this](const std::vector<observation::Observation>& history, std::uint64_t noise_seed) {
      const std::uint64_t seed = noise_seed / 1000003ULL;  // run_rollout's noise seed: seed * 1000003 + answer
      const int answer = static_cast<int>(noise_seed % 1000003ULL);
      const data::Episode& demo = demos.at(seed);
      const size_t t = std::min<size_t>((answer + 1) * kStride - 1, demo.actions.size() - 1);
      {
        const std::lock_guard lock(mutex);
        shown[{seed, answer}] = history.back().rgb;
      }
      return std::vector<Eigen::VectorXd>{spaces::encode(spaces::by_name("C"), robot::default_model(), demo.actions[t])};
    };
    return a;
  }
};

double mean_abs_difference(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::abs(int(a[i]) - int(b[i]));
  return sum / static_cast<double>(a.size());
}

std::map<std::uint64_t, Rollout> run_replay(ReplayActor& replay, const std::string& task,
                                            const std::vector<std::uint64_t>& seeds,
                                            const Ablation& ablation, const DonorRollouts* donors,
                                            std::map<std::uint64_t, data::Episode>* kept = nullptr) {
  std::map<std::uint64_t, Rollout> out;
  replay.shown.clear();
  run_rollouts(
      replay.actor(task), robot::default_model(), seeds, 2, ablation, donors,
      [&](std::uint64_t seed) {
        Recording r;
        r.keep_episode = kept != nullptr;
        r.episode.seed = seed;
        return r;
      },
      [&](const Rollout& r, Recording& record) {
        out[r.seed] = r;
        if (kept) (*kept)[r.seed] = std::move(record.episode);
      },
      [] { return false; });
  return out;
}

// A black image is all zeros; another rollout's image is what the camera saw
// at the same step of the next seed's rollout (posed again from its states),
// not what its own camera sees; either way the camera moves as commanded, so
// the target is in view as often as with its own images.
TEST(Rollouts, ImageAblationsShowBlackOrAnotherRolloutsImageWhileTheCameraMoves) {
  const std::vector<std::uint64_t> seeds{5, 6};
  ReplayActor replay("pick_place", seeds);
  std::map<std::uint64_t, data::Episode> kept;
  const auto own = run_replay(replay, "pick_place", seeds, {}, nullptr, &kept);
  const auto seen = replay.shown;
  ASSERT_FALSE(seen.empty());
  for (std::uint64_t seed : seeds) ASSERT_TRUE(own.at(seed).success) << seed;

  const auto black = run_replay(replay, "pick_place", seeds, {{}, ImageContent::black}, nullptr);
  for (const auto& [key, image] : replay.shown) {
    ASSERT_EQ(image.size(), 32u * 32u * 3u);
    EXPECT_TRUE(std::all_of(image.begin(), image.end(), [](std::uint8_t v) { return v == 0; }));
  }
  for (std::uint64_t seed : seeds) {
    EXPECT_EQ(black.at(seed).steps, own.at(seed).steps);
    EXPECT_DOUBLE_EQ(black.at(seed).target_in_view, own.at(seed).target_in_view);  // measured on its own camera
  }

  DonorRollouts donors;
  donors.by_seed = kept;
  EXPECT_EQ(donors.donor_of(5).seed, 6u);
  EXPECT_EQ(donors.donor_of(6).seed, 5u);  // the first after the last
  const auto other = run_replay(replay, "pick_place", seeds, {{}, ImageContent::other_rollout}, &donors);
  std::vector<double> to_donors;
  for (const auto& [key, image] : replay.shown) {
    const auto [seed, answer] = key;
    const std::uint64_t donor = seed == 5 ? 6 : 5;
    if (answer * ReplayActor::kStride >= std::min(own.at(5).steps, own.at(6).steps)) continue;
    const double to_donor = mean_abs_difference(image, seen.at({donor, answer}));
    const double to_own = mean_abs_difference(image, seen.at({seed, answer}));
    // Posed again from the measured joints, the donor's frames differ from
    // what its camera saw live by under 1 grey level on most, up to 4.2 while the arms move fast.
    EXPECT_LT(to_donor, 6.0) << "seed " << seed << " answer " << answer;
    EXPECT_GT(to_own, 2.0 * to_donor) << "seed " << seed << " answer " << answer;  // 10 or more here
    to_donors.push_back(to_donor);
  }
  ASSERT_GT(to_donors.size(), 40u);
  std::nth_element(to_donors.begin(), to_donors.begin() + to_donors.size() / 2, to_donors.end());
  EXPECT_LT(to_donors[to_donors.size() / 2], 0.5);
  for (std::uint64_t seed : seeds) EXPECT_DOUBLE_EQ(other.at(seed).target_in_view, own.at(seed).target_in_view);
  DonorRollouts one;
  one.by_seed.emplace(5, kept.at(5));
  EXPECT_THROW(one.donor_of(5), std::invalid_argument);
  EXPECT_THROW(run_replay(replay, "pick_place", seeds, {{}, ImageContent::other_rollout}, nullptr), std::invalid_argument);
}

// With the expert's viewpoint the policy's camera commands are ignored: the
// camera goes where the expert's rule puts it on the live scene, aimed at the
// TCP, and the gripper arm is the policy's.
TEST(Rollouts, AnExpertViewpointPutsTheCameraWhereTheExpertsRuleSays) {
  const robot::RobotModel& model = robot::default_model();
  for (const std::string task : {"pick_place", "microwave"}) {
    const std::vector<std::uint64_t> seeds{7};
    ReplayActor replay(task, seeds);
    std::map<std::uint64_t, data::Episode> own_kept, expert_kept;
    run_replay(replay, task, seeds, {}, nullptr, &own_kept);
    const auto driven = run_replay(replay, task, seeds, {{ViewpointMode::expert, 0}, ImageContent::seen}, nullptr, &expert_kept);
    ASSERT_TRUE(driven.at(7).success) << task;
    sim::World world(task, model);
    world.reset(7);
    expert::ViewpointController rule(world);
    const data::Episode& e = expert_kept.at(7);
    ASSERT_GT(e.length(), 150) << task;
    const int manip = robot::arm_offset(robot::Arm::manipulation);
    double worst_survey = 0, worst_vantage = 0;
    for (int t = 0; t < e.length(); ++t) {
      world.set_pose(e.qpos[t], e.object[t]);
      const robot::Vec3 camera = robot::forward_kinematics(model, e.qpos[t]).camera.p_world;
      const double off = (camera - rule.camera_position(world, t / sim::kControlHz)).norm();
      // pick_place's camera reaches the survey point (1 s from the start); in
      // both tasks it then reaches and follows its vantage point.
      if (t >= 0.7 * sim::kControlHz && t < 1.0 * sim::kControlHz) worst_survey = std::max(worst_survey, off);
      if (t >= 2.0 * sim::kControlHz) worst_vantage = std::max(worst_vantage, off);
      const auto arm = [&](const data::Episode& ep) { return ep.qpos[t].segment<robot::kArmDofs>(manip); };
      if (t < own_kept.at(7).length()) {
        EXPECT_LT((arm(e) - arm(own_kept.at(7))).norm(), 0.05) << task << ": the gripper arm is the policy's, step " << t;
      }
    }
    if (task == "pick_place") EXPECT_LT(worst_survey, 0.05);
    EXPECT_LT(worst_vantage, 0.05) << task;
  }
}

using testing::TempDir;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(Evaluate, WritesResultsReproduciblyAndRefusesTrainingSeeds) {
  TempDir dir;
  // A tiny state-mode policy trained on three expert demonstrations.
  sim::World world("pick_place", robot::default_model());
  expert::Expert expert(world.model());
  std::vector<data::Episode> episodes;
  for (std::uint64_t seed = 0; seed < 3; ++seed) episodes.push_back(expert::record_episode(world, expert, seed, false));
  policy::TrainOptions t;
  t.model = &robot::default_model();
  t.data = testing::write_dataset(dir.path(), "demos", episodes, world.object_labels());
  t.space = &spaces::by_name("L_E");
  t.config = policy::load_config("tiny");
  t.config.epochs = 1;
  t.out = dir / "run";
  policy::train(t, [](const policy::EpochReport&) {}, [] { return false; });
  // run.json names the robot and the dataset from the run's folder, and the
  // dataset's fingerprint in the standard hash.
  const nlohmann::json run = nlohmann::json::parse(slurp(t.out / "run.json"));
  EXPECT_EQ(run.at("robot_model_hash"), data::robot_model_hash(robot::default_model()));
  EXPECT_EQ(run.at("dataset"), t.data.string());
  EXPECT_EQ(run.at("dataset_from_run"), fs::relative(t.data, t.out).string());
  EXPECT_EQ(fs::path(run.at("dataset_from_run").get<std::string>()).is_relative(), true);
  EXPECT_EQ(run.at("fingerprint_version"), 2);
  EXPECT_EQ(run.at("dataset_fingerprint").get<std::string>().size(), 16u);

  EvalOptions o;
  o.model = &robot::default_model();
  o.run_dir = t.out;
  o.episodes = 3;
  o.first_seed = 1000;
  o.workers = 3;
  const auto quiet = [](const EvalProgress&) {};
  const auto never = [] { return false; };
  const Summary s = evaluate(o, quiet, never);
  EXPECT_EQ(s.episodes, 3);
  {
    // A robot with its camera mounted elsewhere is not the one the policy was trained for.
    robot::RobotModel other = robot::default_model();
    other.p_flange_cam.x() += 0.02;
    EvalOptions elsewhere = o;
    elsewhere.model = &other;
    elsewhere.out = dir / "other_robot";
    try {
      evaluate(elsewhere, quiet, never);
      ADD_FAILURE() << "a policy of another robot was evaluated";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("another robot"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(elsewhere.out));
  }
  {
    // The rotation frame is a setting: a run in the world frame records it and
    // is evaluated in it, and a run from before the setting (no
    // "rotation_frame" in run.json) gave its rotations in the world frame, so
    // it is evaluated as one: the same rollouts as the run that records it.
    EXPECT_EQ(run.at("rotation_frame"), "arm_mount");
    policy::TrainOptions ee = t;
    ee.space = &spaces::by_name("E_E");
    ee.rotation_frame = spaces::RotationFrame::world;
    ee.out = dir / "run_ee";
    policy::train(ee, [](const policy::EpochReport&) {}, [] { return false; });
    EXPECT_EQ(nlohmann::json::parse(slurp(ee.out / "run.json")).at("rotation_frame"), "world");
    EXPECT_EQ(policy::Policy(ee.out).rotation_frame(), spaces::RotationFrame::world);
    EvalOptions world_ee = o;
    world_ee.run_dir = ee.out;
    world_ee.episodes = 2;
    world_ee.out = dir / "world_ee";
    evaluate(world_ee, quiet, never);
    const std::string kept = slurp(t.out / "run.json");
    for (const fs::path& run_dir : {t.out, ee.out}) {
      nlohmann::json old = nlohmann::json::parse(slurp(run_dir / "run.json"));
      old.erase("rotation_frame");
      std::ofstream(run_dir / "run.json") << old.dump();
    }
    EXPECT_EQ(policy::Policy(ee.out).rotation_frame(), spaces::RotationFrame::world);
    EvalOptions old_ee = world_ee;
    old_ee.out = dir / "old_ee";
    evaluate(old_ee, quiet, never);
    EXPECT_EQ(slurp(old_ee.out / "rollouts.csv"), slurp(world_ee.out / "rollouts.csv"));
    // Resumed in another frame than it began in, a run is refused by name.
    policy::TrainOptions resumed = ee;
    resumed.rotation_frame = spaces::RotationFrame::arm_mount;
    resumed.resume = true;
    try {
      policy::train(resumed, [](const policy::EpochReport&) {}, [] { return false; });
      ADD_FAILURE() << "a world-frame run was resumed in the arm-mount frame";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("--rotation-frame world"), std::string::npos) << e.what();
    }
    EvalOptions old_le = o;
    old_le.episodes = 1;
    old_le.out = dir / "old_le";
    EXPECT_EQ(evaluate(old_le, quiet, never).episodes, 1);
    std::ofstream(t.out / "run.json") << kept;
  }
  EXPECT_EQ(s.space, "L_E");
  const fs::path out = t.out / "eval" / "latest";
  const nlohmann::json summary = nlohmann::json::parse(slurp(out / "summary.json"));
  for (const char* key : {"task", "space", "checkpoint", "episodes", "first_seed", "success_rate", "success_ci95",
                          "duration_mean_steps", "duration_std_steps", "wall_s"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  const std::string rollouts = slurp(out / "rollouts.csv");
  EXPECT_EQ(std::count(rollouts.begin(), rollouts.end(), '\n'), 4);  // header + 3

  // Never overwritten without --force; run again, the same rollouts.
  EXPECT_THROW(evaluate(o, quiet, never), std::runtime_error);
  o.force = true;
  evaluate(o, quiet, never);
  EXPECT_EQ(slurp(out / "rollouts.csv"), rollouts);
  // One worker instead of three: the same rollouts (900-step failures here,
  // where a rounding difference would show) and the same summary.
  o.workers = 1;
  evaluate(o, quiet, never);
  EXPECT_EQ(slurp(out / "rollouts.csv"), rollouts);
  nlohmann::json single = nlohmann::json::parse(slurp(out / "summary.json"));
  single.erase("wall_s");
  nlohmann::json parallel = summary;
  parallel.erase("wall_s");
  EXPECT_EQ(single, parallel);
  for (const char* seed : {"\n1000,", "\n1001,", "\n1002,"}) EXPECT_NE(rollouts.find(seed), std::string::npos);

  // An interrupted evaluation (its last row lost) resumed: the progress counts
  // the finished rollouts, and the result is the same.
  fs::remove(out / "summary.json");
  {
    const std::string header_and_two = rollouts.substr(0, rollouts.find("\n1002,") + 1);
    std::ofstream(out / "rollouts.csv") << header_and_two;
  }
  o.force = false;
  o.resume = true;
  std::vector<EvalProgress> seen;
  evaluate(o, [&](const EvalProgress& p) { seen.push_back(p); }, never);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].last.seed, 1002u);
  EXPECT_EQ(seen[0].resumed, 2);
  EXPECT_EQ(seen[0].done, 3);
  EXPECT_EQ(seen[0].successes, static_cast<int>(std::lround(summary["success_rate"].get<double>() * 3)));
  EXPECT_EQ(slurp(out / "rollouts.csv"), rollouts);
  o.resume = false;

  // With --save-rollouts the rollouts are kept as a dataset: one demo per
  // rollout, in seed order, as long as rollouts.csv says.
  o.force = true;
  o.save_rollouts = true;
  evaluate(o, quiet, never);
  EXPECT_EQ(slurp(out / "rollouts.csv"), rollouts);  // recording changes nothing
  const data::DatasetReader saved(out / "rollouts.h5");
  ASSERT_EQ(saved.info().num_demos, 3);
  EXPECT_EQ(saved.info().object_labels, world.object_labels());
  for (int i = 0; i < 3; ++i) {
    const data::Episode e = saved.episode(i);
    EXPECT_EQ(e.seed, 1000u + i);
    EXPECT_EQ(e.source, "policy");
    EXPECT_EQ(e.actions.size(), e.qpos.size());
    // The chunks the policy predicted: the first at step 0, then one each
    // time the last ran out, each of the network's horizon in L_E's numbers.
    ASSERT_FALSE(e.chunks.empty());
    EXPECT_EQ(e.chunks.space, "L_E");
    EXPECT_EQ(e.chunks.dim, static_cast<int>(spaces::labels(spaces::by_name("L_E")).size()));
    EXPECT_EQ(e.chunks.horizon, t.config.n_action_steps);
    EXPECT_EQ(e.chunks.steps.front(), 0);
    for (size_t k = 1; k < e.chunks.steps.size(); ++k) {
      EXPECT_EQ(e.chunks.steps[k] - e.chunks.steps[k - 1], t.config.n_action_steps * t.config.frame_stride);
    }
    EXPECT_EQ(e.chunks.actions.size(), e.chunks.steps.size() * e.chunks.horizon * e.chunks.dim);
    const std::string row = "\n" + std::to_string(1000 + i) + "," + (e.success ? "1" : "0") + "," +
                            std::to_string(e.length()) + ",";
    EXPECT_NE(rollouts.find(row), std::string::npos) << row;
  }
  EXPECT_FALSE(fs::exists(out / "rollouts.parts"));
  o.save_rollouts = false;
  o.force = false;

  // Seeds used for the training data are refused.
  o.first_seed = 1;
  EXPECT_THROW(evaluate(o, quiet, never), std::invalid_argument);
}

}  // namespace
}  // namespace lookat::eval
