#include "spaces/spaces.h"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <random>

#include "geometry/rotation.h"
#include "support/lookat_goals.h"

namespace lookat::spaces {
namespace {

using robot::default_model;
using robot::Mat3;
using robot::Vec3;

// Configurations where the camera looks at the TCP (support/lookat_goals.h),
// with a gripper opening, so every space's target is reachable from them.
std::vector<Config> reachable_configs(int count) {
  std::mt19937 rng(21);
  std::vector<Config> out;
  for (int i = 0; i < count; ++i) {
    Config q = testing::lookat_goals().at(i);
    q[robot::kGripper] = 0.085 * (0.5 + 0.5 * std::uniform_real_distribution<double>(0.0, 1.0)(rng));
    out.push_back(q);
  }
  return out;
}

Mat3 rotation_at(Rotation r, const Eigen::VectorXd& x, int at) {
  switch (r) {
    case Rotation::euler: return geometry::matrix_from_euler(x.segment<3>(at));
    case Rotation::quaternion: return geometry::matrix_from_quat(x.segment<4>(at));
    case Rotation::axis_angle: return geometry::matrix_from_axis_angle(x.segment<4>(at));
    case Rotation::none: break;
  }
  return Mat3::Identity();
}

// Same positions and gripper (1e-4 m), same rotations (1e-3 rad): Euler
// angles at +-pi, q and -q, and axis-angle at pi describe one rotation twice.
void expect_same_point(const Space& space, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (space.rotation == Rotation::none) {
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9) << space.name;
    return;
  }
  const int k = space.rotation == Rotation::euler ? 3 : 4;
  EXPECT_LT((a.head<3>() - b.head<3>()).norm(), 1e-4) << space.name;
  EXPECT_LT((a.segment<3>(3 + k) - b.segment<3>(3 + k)).norm(), 1e-4) << space.name;
  EXPECT_NEAR(a[space.dim - 1], b[space.dim - 1], 1e-12) << space.name;
  EXPECT_LT(geometry::rotation_angle(rotation_at(space.rotation, a, 3), rotation_at(space.rotation, b, 3)), 1e-3)
      << space.name;
  if (space.camera_rotation) {
    EXPECT_LT(geometry::rotation_angle(rotation_at(space.rotation, a, 6 + k), rotation_at(space.rotation, b, 6 + k)),
              1e-3)
        << space.name;
  }
}

TEST(Spaces, ViewpointRotationIsSmallWhenTheCameraLooksDown) {
  // The viewpoint end-effector frame is the camera frame turned half a turn
  // about x, given in the viewpoint arm's mount frame (turned by pi: it faces
  // the gripper arm): a camera looking straight down with its image right
  // (camera y) along world +y, the mount's -y, is the identity.
  ik::Solver solver(robot::default_model());
  const robot::Kinematics home = robot::forward_kinematics(default_model(), default_model().home);
  const Mat3 R_cam_down = geometry::matrix_from_euler(Vec3(std::numbers::pi, 0, std::numbers::pi));
  ASSERT_LT((R_cam_down.col(2) + Vec3::UnitZ()).norm(), 1e-12);
  ASSERT_LT((R_cam_down.col(1) - Vec3::UnitY()).norm(), 1e-12);
  ASSERT_LT((R_world_mount(default_model(), robot::Arm::viewpoint) * Vec3::UnitY() + Vec3::UnitY()).norm(), 1e-12);
  const ik::Result r = solver.solve(
      ik::EeTarget{home.tcp.p_world, home.tcp.R_world, home.tcp.p_world + Vec3(0.25, 0, 0.3), R_cam_down},
      default_model().home);
  ASSERT_EQ(r.status, ik::Status::converged);
  const Eigen::VectorXd x = encode(by_name("E_E"), default_model(), r.q);
  EXPECT_LT(x.segment<3>(9).norm(), 1e-3);
}

// Only the spaces that carry the rotation of a turned arm's mount changed
// when the rotations moved from the world frame to the arms' mount frames.
TEST(Spaces, RotationFrameMattersWhereAnArmsMountIsTurned) {
  for (const char* name : {"E_E", "E_Q", "E_AA"}) EXPECT_TRUE(rotation_frame_matters(by_name(name), default_model())) << name;
  for (const char* name : {"C", "L_E", "L_Q", "L_AA", "M_C", "M_E"}) {
    EXPECT_FALSE(rotation_frame_matters(by_name(name), default_model())) << name;
  }
  robot::RobotModel turned = default_model();
  turned.mounts[static_cast<int>(robot::Arm::manipulation)].yaw = 0.5;
  EXPECT_TRUE(rotation_frame_matters(by_name("L_E"), turned));
  EXPECT_FALSE(rotation_frame_matters(by_name("C"), turned));
  // Encode and decode agree in the turned frame: the gripper's pose comes back.
  ik::Solver solver(turned);
  const Eigen::VectorXd x = encode(by_name("E_E"), turned, turned.home);
  const Decoded d = decode(by_name("E_E"), solver, x, turned.home);
  EXPECT_LT((encode(by_name("E_E"), turned, d.q) - x).norm(), 1e-3);
}


// The world frame, kept as a setting: on the default robot it changes the
// camera's rotation only (the viewpoint arm's mount is turned by pi, the
// gripper arm's not), puts the camera's yaw at the wrap, and decodes back to
// the same pose.
TEST(Spaces, TheWorldFrameTurnsOnlyTheCamerasRotationAndRoundTrips) {
  EXPECT_EQ(parse_rotation_frame("world"), RotationFrame::world);
  EXPECT_EQ(parse_rotation_frame("arm_mount"), RotationFrame::arm_mount);
  EXPECT_EQ(rotation_frame_name(kDefaultRotationFrame), "arm_mount");
  try {
    parse_rotation_frame("mount");
    ADD_FAILURE() << "an unknown frame was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("arm_mount"), std::string::npos) << e.what();
  }
  const robot::RobotModel& model = default_model();
  const Space& ee = by_name("E_E");
  const Eigen::VectorXd mount = encode(ee, model, model.home, RotationFrame::arm_mount);
  const Eigen::VectorXd world = encode(ee, model, model.home, RotationFrame::world);
  // p_m, eul_m, p_v the same; eul_v differs; g the same.
  EXPECT_LT((mount.head<9>() - world.head<9>()).norm(), 1e-12);
  EXPECT_EQ(mount[12], world[12]);
  EXPECT_GT((mount.segment<3>(9) - world.segment<3>(9)).norm(), 1.0);
  EXPECT_GT(std::abs(world[11]), 2.5);  // the camera's yaw near +-pi in the world frame
  for (const char* name : {"C", "L_E", "L_Q", "L_AA"}) {
    EXPECT_EQ(encode(by_name(name), model, model.home, RotationFrame::world),
              encode(by_name(name), model, model.home, RotationFrame::arm_mount)) << name;
  }
  ik::Solver solver(model);
  for (const char* name : {"E_E", "E_Q", "E_AA"}) {
    const Space& s = by_name(name);
    const Decoded d = decode(s, solver, encode(s, model, model.home, RotationFrame::world), model.home, RotationFrame::world);
    EXPECT_EQ(d.ik.status, ik::Status::converged) << name;
    const Eigen::VectorXd back = encode(s, model, d.q, RotationFrame::world);
    EXPECT_LT((back - encode(s, model, model.home, RotationFrame::world)).norm(), 1e-3) << name;
    // Read in the other frame, the same vector asks for another camera pose.
    const Decoded other = decode(s, solver, encode(s, model, model.home, RotationFrame::world), model.home,
                                 RotationFrame::arm_mount);
    EXPECT_GT((encode(s, model, other.q, RotationFrame::world) - back).norm(), 0.1) << name;
  }
}
TEST(Spaces, TableMatchesThePaper) {
  const std::vector<std::pair<std::string, int>> expected = {{"C", 17},   {"E_E", 13}, {"E_Q", 15}, {"E_AA", 15},
                                                             {"L_E", 10}, {"L_Q", 11}, {"L_AA", 11}};
  ASSERT_EQ(all().size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    const Space& s = all()[i];
    EXPECT_EQ(s.name, expected[i].first);
    EXPECT_EQ(s.dim, expected[i].second);
    EXPECT_EQ(static_cast<int>(labels(s).size()), s.dim) << s.name;
    EXPECT_EQ(&by_name(s.name), &s);
    EXPECT_EQ(encode(s, default_model(), default_model().home).size(), s.dim);
    const Bounds b = bounds(s, default_model());
    EXPECT_EQ(b.lower.size(), s.dim);
    EXPECT_TRUE((b.lower.array() < b.upper.array()).all()) << s.name;
  }
  EXPECT_EQ(layout(by_name("L_Q")), "p_m(3) q_m(4) p_v(3) g(1)");
  EXPECT_EQ(layout(by_name("E_AA")), "p_m(3) aa_m(4) p_v(3) aa_v(4) g(1)");
  EXPECT_EQ(labels(by_name("E_E"))[5], "eul_m.yaw");
  EXPECT_EQ(labels(by_name("C"))[16], "gripper");
}

TEST(Spaces, UnknownNameNamesTheValidOnes) {
  try {
    by_name("L_X");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("L_X"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("C, E_E, E_Q, E_AA, L_E, L_Q, L_AA, M_C, M_E"), std::string::npos);
  }
}

TEST(Spaces, EncodeDecodeRoundTripsInEverySpace) {
  const std::vector<Config> goals = reachable_configs(12);
  ik::Solver solver(robot::default_model());
  std::mt19937 rng(22);
  for (const Space& space : all()) {
    for (const Config& goal : goals) {
      const Eigen::VectorXd x = encode(space, default_model(), goal);
      // Start from a nearby configuration, as a policy's next action would.
      Config now = goal;
      for (int i = 0; i < robot::kSolveDim; ++i) now[i] += std::uniform_real_distribution<double>(-0.08, 0.08)(rng);
      now = robot::clamp_to_limits(default_model(), now);
      const Decoded d = decode(space, solver, x, now);
      EXPECT_EQ(d.ik.status, ik::Status::converged) << space.name;
      EXPECT_TRUE(robot::within_limits(default_model(), d.q));
      const Eigen::VectorXd back = encode(space, default_model(), d.q);
      expect_same_point(space, x, back);
      if (space.inverse == Inverse::lookat_ik) {
        // The optical axis passes within 1 mm of the visual target (the TCP).
        const robot::Kinematics k = robot::forward_kinematics(default_model(), d.q);
        const Vec3 v = k.tcp.p_world - k.camera.p_world;
        const Vec3 w = k.camera.R_world.col(2);
        EXPECT_GT(v.dot(w), 0.0);
        EXPECT_LT((v - v.dot(w) * w).norm(), 1e-3) << space.name;
      }
      const Bounds b = bounds(space, default_model());
      EXPECT_TRUE((x.array() >= b.lower.array()).all() && (x.array() <= b.upper.array()).all()) << space.name;
    }
  }
}

TEST(Spaces, CIsTheIdentityAndClampsToTheLimits) {
  ik::Solver solver(robot::default_model());
  const Space& c = by_name("C");
  Config x = default_model().home;
  EXPECT_EQ(decode(c, solver, x, Config::Zero()).q, x);
  x[4] = 100.0;
  const Decoded d = decode(c, solver, x, default_model().home);
  EXPECT_EQ(d.ik.status, ik::Status::not_converged);
  EXPECT_TRUE(robot::within_limits(default_model(), d.q));
}

TEST(Spaces, NetworkOutputsAreNormalisedBeforeIk) {
  // A policy emits quaternions and axes of any length: the pose reached is the
  // one the unit-length vector names.
  const std::vector<Config> goals = reachable_configs(1);
  ik::Solver solver(robot::default_model());
  for (const char* name : {"L_Q", "L_AA", "E_Q"}) {
    const Space& space = by_name(name);
    const Eigen::VectorXd unit = encode(space, default_model(), goals[0]);
    Eigen::VectorXd x = unit;
    x.segment<4>(3) *= name[2] == 'Q' ? 1.7 : 1.0;
    if (name[2] == 'A') x.segment<3>(3) *= 0.4;  // axis only; the angle stays
    const Decoded d = decode(space, solver, x, goals[0]);
    EXPECT_EQ(d.ik.status, ik::Status::converged) << name;
    const Eigen::VectorXd reached = encode(space, default_model(), d.q);
    EXPECT_LT((reached - unit).cwiseAbs().maxCoeff(), 2e-3) << name << ": reached " << reached.transpose()
                                                            << "\n  instead of " << unit.transpose();
  }
}

TEST(Spaces, BadVectorsAreRejectedOrInvalid) {
  ik::Solver solver(robot::default_model());
  const Space& space = by_name("L_E");
  EXPECT_THROW(decode(space, solver, Eigen::VectorXd::Zero(9), default_model().home), std::invalid_argument);
  Eigen::VectorXd x = encode(space, default_model(), default_model().home);
  x[1] = std::numeric_limits<double>::quiet_NaN();
  const Decoded d = decode(space, solver, x, default_model().home);
  EXPECT_EQ(d.ik.status, ik::Status::invalid_input);
  EXPECT_TRUE(d.q.allFinite());
  Eigen::VectorXd q = encode(by_name("L_Q"), default_model(), default_model().home);
  q.segment<4>(3).setZero();  // no rotation at all
  EXPECT_EQ(decode(by_name("L_Q"), solver, q, default_model().home).ik.status, ik::Status::invalid_input);
}

TEST(Spaces, GripperWidthIsTheLastEntryEverywhere) {
  Config c = default_model().home;
  c[robot::kGripper] = 0.042;
  for (const auto& list : {all(), manipulation_only()}) {
    for (const Space& s : list) EXPECT_EQ(encode(s, default_model(), c)[s.dim - 1], 0.042) << s.name;
  }
}

TEST(Spaces, ManipulationOnlySpacesMoveTheGripperArmAndLeaveTheCameraWhereItIs) {
  ASSERT_EQ(manipulation_only().size(), 2u);
  EXPECT_EQ(by_name("M_C").dim, 9);
  EXPECT_EQ(by_name("M_E").dim, 7);
  EXPECT_EQ(layout(by_name("M_E")), "p_m(3) eul_m(3) g(1)");
  EXPECT_EQ(labels(by_name("M_C")).front(), "manip_rail");
  EXPECT_EQ(labels(by_name("M_C")).back(), "gripper");
  const std::vector<Config> goals = reachable_configs(8);
  ik::Solver solver(robot::default_model());
  const int view = robot::arm_offset(robot::Arm::viewpoint);
  for (const Space& space : manipulation_only()) {
    for (size_t i = 0; i + 1 < goals.size(); ++i) {
      const Config& goal = goals[i];
      // Now: near the goal for the gripper arm, somewhere else for the camera arm.
      Config now = goal;
      now.segment<robot::kArmDofs>(view) = goals[i + 1].segment<robot::kArmDofs>(view);
      now[robot::kManipRail + 2] += 0.05;
      const Eigen::VectorXd x = encode(space, default_model(), goal);
      ASSERT_EQ(x.size(), space.dim);
      ASSERT_EQ(static_cast<int>(labels(space).size()), space.dim);
      const Decoded d = decode(space, solver, x, now);
      EXPECT_EQ(d.ik.status, ik::Status::converged) << space.name;
      EXPECT_EQ(d.q.segment<robot::kArmDofs>(view), now.segment<robot::kArmDofs>(view)) << space.name;
      EXPECT_NEAR(d.q[robot::kGripper], goal[robot::kGripper], 1e-12) << space.name;
      const robot::Kinematics want = robot::forward_kinematics(default_model(), goal);
      const robot::Kinematics got = robot::forward_kinematics(default_model(), d.q);
      EXPECT_LT((got.tcp.p_world - want.tcp.p_world).norm(), 1e-4) << space.name;
      EXPECT_LT((got.tcp.R_world - want.tcp.R_world).norm(), 1e-3) << space.name;
      const Bounds b = bounds(space, default_model());
      EXPECT_TRUE((x.array() >= b.lower.array()).all() && (x.array() <= b.upper.array()).all()) << space.name;
    }
  }
  // M_C passes the gripper arm's joints through unchanged.
  const Eigen::VectorXd x = encode(by_name("M_C"), default_model(), goals[0]);
  EXPECT_EQ(decode(by_name("M_C"), solver, x, goals[1]).q.segment<robot::kArmDofs>(robot::kManipRail),
            goals[0].segment<robot::kArmDofs>(robot::kManipRail));
}

}  // namespace
}  // namespace lookat::spaces
