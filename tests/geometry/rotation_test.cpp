#include "geometry/rotation.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace lookat::geometry {
namespace {

constexpr double kPi = std::numbers::pi;

Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return matrix_from_quat(Quat(n(rng), n(rng), n(rng), n(rng)));
}

TEST(Rotation, QuaternionRoundTripInPositiveHemisphere) {
  std::mt19937 rng(1);
  for (int i = 0; i < 200; ++i) {
    const Mat3 R = random_rotation(rng);
    const Quat q = quat_from_matrix(R);
    EXPECT_GE(q[0], 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_LT((matrix_from_quat(q) - R).norm(), 1e-12);
  }
}

TEST(Rotation, QuaternionProductComposesRotations) {
  std::mt19937 rng(2);
  const Mat3 A = random_rotation(rng), B = random_rotation(rng);
  EXPECT_LT((matrix_from_quat(quat_multiply(quat_from_matrix(A), quat_from_matrix(B))) - A * B).norm(), 1e-12);
  EXPECT_LT((matrix_from_quat(quat_conjugate(quat_from_matrix(A))) - A.transpose()).norm(), 1e-12);
}

TEST(Rotation, EulerIsExtrinsicXyz) {
  // Roll alone turns world y into world z; yaw alone turns x into y.
  EXPECT_LT((matrix_from_euler(Vec3(kPi / 2, 0, 0)) * Vec3::UnitY() - Vec3::UnitZ()).norm(), 1e-12);
  EXPECT_LT((matrix_from_euler(Vec3(0, 0, kPi / 2)) * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-12);
  // Extrinsic x-y-z: roll first about the fixed x, then pitch about y, then yaw about z.
  const Vec3 rpy(0.3, -0.4, 1.1);
  const Mat3 expected = Eigen::AngleAxisd(rpy[2], Vec3::UnitZ()).toRotationMatrix() *
                        Eigen::AngleAxisd(rpy[1], Vec3::UnitY()).toRotationMatrix() *
                        Eigen::AngleAxisd(rpy[0], Vec3::UnitX()).toRotationMatrix();
  EXPECT_LT((matrix_from_euler(rpy) - expected).norm(), 1e-12);
}

TEST(Rotation, EulerRoundTrip) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-kPi, kPi), pitch(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (int i = 0; i < 200; ++i) {
    const Vec3 rpy(angle(rng), pitch(rng), angle(rng));
    EXPECT_LT((euler_from_matrix(matrix_from_euler(rpy)) - rpy).norm(), 1e-9) << rpy.transpose();
  }
  // At gimbal lock the rotation still round-trips.
  const Mat3 locked = matrix_from_euler(Vec3(0.2, kPi / 2, 0.5));
  EXPECT_LT((matrix_from_euler(euler_from_matrix(locked)) - locked).norm(), 1e-9);
}

TEST(Rotation, AxisAngleRoundTripWithAngleInZeroPi) {
  std::mt19937 rng(4);
  for (int i = 0; i < 200; ++i) {
    const Mat3 R = random_rotation(rng);
    const AxisAngle aa = axis_angle_from_matrix(R);
    EXPECT_GE(aa[3], 0.0);
    EXPECT_LE(aa[3], kPi);
    EXPECT_NEAR(aa.head<3>().norm(), 1.0, 1e-12);
    EXPECT_LT((matrix_from_axis_angle(aa) - R).norm(), 1e-9);
  }
  const AxisAngle identity = axis_angle_from_matrix(Mat3::Identity());
  EXPECT_EQ(identity, AxisAngle(1, 0, 0, 0));
  // A non-unit axis is normalised.
  EXPECT_LT((matrix_from_axis_angle(AxisAngle(0, 0, 5, kPi / 2)) * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-12);
}

TEST(Rotation, LogExpRoundTrip) {
  std::mt19937 rng(5);
  for (int i = 0; i < 200; ++i) {
    const Mat3 R = random_rotation(rng);
    const Vec3 v = log_so3(R);
    EXPECT_LE(v.norm(), kPi + 1e-12);
    EXPECT_LT((exp_so3(v) - R).norm(), 1e-9);
  }
  EXPECT_LT(log_so3(Mat3::Identity()).norm(), 1e-15);
  EXPECT_NEAR(log_so3(exp_so3(Vec3(0, 0, 1e-9))).z(), 1e-9, 1e-20);
}

TEST(Rotation, DisplacementDistanceIsZeroForAntipodesAndMatchesTheAngle) {
  std::mt19937 rng(6);
  for (int i = 0; i < 100; ++i) {
    const Mat3 R = random_rotation(rng);
    const Quat q = quat_from_matrix(R);
    EXPECT_NEAR(quat_displacement_distance(q, q), 0.0, 1e-24);
    EXPECT_NEAR(quat_displacement_distance(q, -q), 0.0, 1e-24);
    // d = (theta / 2)^2 for the angle theta between the two rotations, either sign.
    const double theta = std::uniform_real_distribution<double>(0.0, kPi)(rng);
    const Vec3 axis = Vec3::Random().normalized();
    const Mat3 R2 = R * exp_so3(theta * axis);
    const Quat q2 = quat_from_matrix(R2);
    EXPECT_NEAR(quat_displacement_distance(q, q2), theta * theta / 4, 1e-9);
    EXPECT_NEAR(quat_displacement_distance(q, -q2), theta * theta / 4, 1e-9);
    EXPECT_NEAR(quat_displacement_distance(q2, q), theta * theta / 4, 1e-9);
    EXPECT_NEAR(rotation_distance(R, R2), theta * theta / 4, 1e-9);
    EXPECT_NEAR(rotation_angle(R, R2), theta, 1e-9);
  }
}

TEST(Rotation, LookAtFrameIsUpright) {
  const Vec3 forward(-1.0, 0.3, -0.6);
  const Mat3 R = look_at_rotation(forward);
  EXPECT_LT((R.col(2) - forward.normalized()).norm(), 1e-12);
  EXPECT_NEAR(R.col(1).z(), 0.0, 1e-12);  // image right is horizontal
  EXPECT_GT(R.col(0).z(), 0.0);           // image up points up
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace lookat::geometry
