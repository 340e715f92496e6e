#include "geometry/rotation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace lookat::geometry {

Quat quat_from_matrix(const Mat3& R) {
  const Eigen::Quaterniond e(R);  // Shepperd's method, numerically safe
  Quat q(e.w(), e.x(), e.y(), e.z());
  q.normalize();
  if (q[0] < 0.0) q = -q;
  return q;
}

Mat3 matrix_from_quat(const Quat& q) {
  const Quat n = q.normalized();
  return Eigen::Quaterniond(n[0], n[1], n[2], n[3]).toRotationMatrix();
}

Quat quat_multiply(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

Quat quat_conjugate(const Quat& q) { return {q[0], -q[1], -q[2], -q[3]}; }

Vec3 euler_from_matrix(const Mat3& R) {
  const double sin_pitch = std::clamp(-R(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sin_pitch);
  if (std::abs(sin_pitch) > 1.0 - 1e-12) {
    // Gimbal lock: roll and yaw act about the same axis; put it all in yaw.
    return {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};
  }
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Mat3 matrix_from_euler(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Vec3::UnitZ()) * Eigen::AngleAxisd(rpy[1], Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy[0], Vec3::UnitX()))
      .toRotationMatrix();
}

AxisAngle axis_angle_from_matrix(const Mat3& R) {
  const Vec3 v = log_so3(R);
  const double angle = v.norm();
  if (angle < 1e-12) return {1.0, 0.0, 0.0, 0.0};
  const Vec3 axis = v / angle;
  return {axis[0], axis[1], axis[2], angle};
}

Mat3 matrix_from_axis_angle(const AxisAngle& aa) {
  const Vec3 axis = aa.head<3>();
  const double n = axis.norm();
  if (n < 1e-12) return Mat3::Identity();
  return exp_so3(axis / n * aa[3]);
}

Vec3 quat_log(const Quat& q) {
  const Vec3 v = q.tail<3>();
  const double s = v.norm();
  if (s < 1e-15) return Vec3::Zero();
  // atan2 is accurate for every angle, unlike acos(w) near w = +-1.
  return v * (std::atan2(s, q[0]) / s);
}

Vec3 log_so3(const Mat3& R) {
  Quat q = quat_from_matrix(R);  // w >= 0, so the angle is in [0, pi]
  return 2.0 * quat_log(q);
}

Mat3 exp_so3(const Vec3& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Mat3::Identity() + skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

double quat_displacement_distance(const Quat& q1, const Quat& q2) {
  const Quat a = q1.normalized();
  const Quat b = q2.normalized();
  const Quat disp = quat_multiply(quat_conjugate(a), b);
  return std::min(quat_log(disp).squaredNorm(), quat_log(-disp).squaredNorm());
}

double rotation_distance(const Mat3& R1, const Mat3& R2) {
  const double half_angle = 0.5 * rotation_angle(R1, R2);
  return half_angle * half_angle;
}

double rotation_angle(const Mat3& R1, const Mat3& R2) {
  return log_so3(R1.transpose() * R2).norm();
}

Mat3 look_at_rotation(const Vec3& forward) {
  const Vec3 z = forward.normalized();
  const Vec3 y = z.cross(Vec3::UnitZ()).normalized();
  Mat3 R;
  R << y.cross(z), y, z;
  return R;
}

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0;
  return m;
}

}  // namespace lookat::geometry
