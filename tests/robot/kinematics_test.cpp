#include "robot/kinematics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "geometry/rotation.h"

namespace lookat::robot {
namespace {

Config random_config(std::mt19937& rng, const RobotModel& model) {
  Config c;
  for (int i = 0; i < kConfigDim; ++i) {
    c[i] = std::uniform_real_distribution<double>(model.lower[i], model.upper[i])(rng);
  }
  return c;
}

// Central differences of the frame position and of the rotation (as a
// world-frame rotation vector) against the analytic geometric Jacobian.
void expect_jacobian_matches(const RobotModel& model, const Config& c, bool camera) {
  const Kinematics k = forward_kinematics(model, c);
  const FramePose& frame = camera ? k.camera : k.tcp;
  const int offset = camera ? kViewRail : kManipRail;
  const double h = 1e-6;
  for (int j = 0; j < kArmDofs; ++j) {
    Config plus = c, minus = c;
    plus[offset + j] += h;
    minus[offset + j] -= h;
    const Kinematics kp = forward_kinematics(model, plus);
    const Kinematics km = forward_kinematics(model, minus);
    const FramePose& fp = camera ? kp.camera : kp.tcp;
    const FramePose& fm = camera ? km.camera : km.tcp;
    const Vec3 linear = (fp.p_world - fm.p_world) / (2 * h);
    const Vec3 angular = geometry::log_so3(fp.R_world * fm.R_world.transpose()) / (2 * h);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(frame.jacobian(r, j), linear[r], 1e-7) << "linear row " << r << " joint " << offset + j;
      EXPECT_NEAR(frame.jacobian(3 + r, j), angular[r], 1e-7) << "angular row " << r << " joint " << offset + j;
    }
  }
}

TEST(Kinematics, JacobiansMatchCentralDifferences) {
  const RobotModel& model = default_model();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Config c = random_config(rng, model);
    expect_jacobian_matches(model, c, false);
    expect_jacobian_matches(model, c, true);
  }
}

TEST(Kinematics, ZeroPoseIsTheFoldedArmOfTheDhTable) {
  // At zero this DH table folds the arm: the upper arm rises d1 + d3, the
  // offsets a3 + a4 and a6 step towards +x, the forearm comes back down d5 and
  // the flange d7, pointing down.
  const RobotModel& model = default_model();
  const Config c = Config::Zero();
  const Kinematics k = forward_kinematics(model, c);
  const LinkFrames frames = link_frames(model, Arm::manipulation, c.segment<kArmDofs>(kManipRail));
  const Vec3 p_base = model.mounts[0].p_world_base0;
  const Vec3 p_flange = frames.p_world[7];
  EXPECT_NEAR(p_flange.z() - p_base.z(), 0.267 + 0.293 - 0.3425 - 0.097, 1e-12);
  EXPECT_NEAR(p_flange.x() - p_base.x(), 0.0525 + 0.0775 + 0.076, 1e-12);
  EXPECT_NEAR(p_flange.y() - p_base.y(), 0.0, 1e-12);
  EXPECT_LT((frames.R_world[7].col(2) + Vec3::UnitZ()).norm(), 1e-12);
  // The TCP sits 0.17 m beyond the flange along flange z, and its frame is the
  // flange frame turned half a turn about x: here the identity.
  EXPECT_LT((k.tcp.p_world - (p_flange + 0.17 * frames.R_world[7].col(2))).norm(), 1e-12);
  EXPECT_LT((k.tcp.R_world - frames.R_world[7] * model.R_flange_tcp).norm(), 1e-12);
}

// The xArm 7's kinematics as UFACTORY publishes them in the *modified* (Craig)
// DH convention ("Kinematic and Dynamic Parameters of xArm 7": per joint d,
// alpha_{i-1}, a_{i-1}; mm and rad), typed in here from that table, apart from
// the standard DH table of robot_model.cpp: a slip in either shows as a
// flange that differs.
struct ModifiedDhRow {
  double d_mm, alpha_prev, a_prev_mm;
};
constexpr double kPi = 3.14159265358979323846;
constexpr ModifiedDhRow kXarm7ModifiedDh[7] = {{267, 0, 0},          {0, -kPi / 2, 0},        {293, kPi / 2, 0},
                                               {0, kPi / 2, 52.5},   {342.5, kPi / 2, 77.5},  {0, kPi / 2, 0},
                                               {97, -kPi / 2, 76}};

Eigen::Isometry3d modified_dh_flange(const Eigen::Matrix<double, 7, 1>& joints) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    const ModifiedDhRow& r = kXarm7ModifiedDh[i];
    T = T * Eigen::AngleAxisd(r.alpha_prev, Vec3::UnitX()) * Eigen::Translation3d(r.a_prev_mm / 1000, 0, 0) *
        Eigen::AngleAxisd(joints[i], Vec3::UnitZ()) * Eigen::Translation3d(0, 0, r.d_mm / 1000);
  }
  return T;
}

TEST(Kinematics, FlangeMatchesTheManufacturersModifiedDhTable) {
  const RobotModel& model = default_model();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Config c = random_config(rng, model);
    for (Arm arm : {Arm::manipulation, Arm::viewpoint}) {
      const Eigen::Matrix<double, kArmDofs, 1> q_arm = c.segment<kArmDofs>(arm_offset(arm));
      const LinkFrames f = link_frames(model, arm, q_arm);
      // The flange in the arm's base frame (DH frame 0, which the rail carries).
      const Vec3 p_base_flange = f.R_world[0].transpose() * (f.p_world[7] - f.p_world[0]);
      const Mat3 R_base_flange = f.R_world[0].transpose() * f.R_world[7];
      const Eigen::Isometry3d expected = modified_dh_flange(q_arm.tail<7>());
      EXPECT_LT((p_base_flange - expected.translation()).norm(), 1e-9) << "trial " << trial;
      EXPECT_LT((R_base_flange - expected.rotation()).norm(), 1e-9) << "trial " << trial;
    }
  }
}

TEST(Kinematics, RailsSlideAlongWorldY) {
  const RobotModel& model = default_model();
  Config c = model.home;
  const Kinematics k0 = forward_kinematics(model, c);
  c[kManipRail] += 0.2;
  c[kViewRail] -= 0.1;
  const Kinematics k1 = forward_kinematics(model, c);
  EXPECT_TRUE((k1.tcp.p_world - k0.tcp.p_world).isApprox(Vec3(0, 0.2, 0), 1e-12));
  EXPECT_TRUE((k1.camera.p_world - k0.camera.p_world).isApprox(Vec3(0, -0.1, 0), 1e-12));
}

TEST(Kinematics, HomePutsTheGripperDownOverTheTableAndTheCameraOnItsSide) {
  // robot_model.cpp documents home as the Look-At IK answer for these targets.
  const RobotModel& model = default_model();
  ASSERT_TRUE(within_limits(model, model.home));
  const Kinematics k = forward_kinematics(model, model.home);
  EXPECT_LT((k.tcp.p_world - Vec3(-0.05, 0.0, 0.25)).norm(), 1e-3);
  EXPECT_LT(geometry::rotation_angle(Mat3::Identity(), k.tcp.R_world), 1e-3);  // pointing down
  EXPECT_LT((k.camera.p_world - Vec3(0.3, 0.0, 0.55)).norm(), 1e-3);
  // The camera looks at the TCP.
  const Vec3 to_tcp = (k.tcp.p_world - k.camera.p_world).normalized();
  EXPECT_GT(to_tcp.dot(k.camera.R_world.col(2)), 0.9999);
}

TEST(RobotModel, JointNamesAndLimits) {
  const RobotModel& model = default_model();
  EXPECT_EQ(joint_name(0), "manip_rail");
  EXPECT_EQ(joint_name(4), "manip_j4");
  EXPECT_EQ(joint_name(8), "view_rail");
  EXPECT_EQ(joint_name(15), "view_j7");
  EXPECT_EQ(joint_name(16), "gripper");
  EXPECT_THROW(joint_name(17), std::out_of_range);
  EXPECT_DOUBLE_EQ(model.upper[kGripper], 0.085);
  EXPECT_DOUBLE_EQ(model.lower[kViewRail + 4], -0.19198);
  Config outside = model.home;
  outside[2] = 10.0;
  EXPECT_FALSE(within_limits(model, outside));
  EXPECT_TRUE(within_limits(model, clamp_to_limits(model, outside)));
}

}  // namespace
}  // namespace lookat::robot
