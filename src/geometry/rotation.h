// Rotations and the paper's rotation distance.
//
// Conventions (used everywhere in lookat):
//  - quaternion: 4 numbers (w, x, y, z), unit norm; from_matrix returns w >= 0;
//  - Euler: extrinsic x-y-z (roll about world x, then pitch about world y, then
//    yaw about world z): R = Rz(yaw) * Ry(pitch) * Rx(roll), pitch in [-pi/2, pi/2];
//  - axis-angle: 4 numbers (unit axis x, y, z, angle), angle in [0, pi];
//  - rotation vector (so(3) log): axis * angle, norm in [0, pi].
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace lookat::geometry {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Vector4d;       ///< (w, x, y, z)
using AxisAngle = Eigen::Vector4d;  ///< (axis x, y, z, angle)

/// \brief Unit quaternion of R, in the hemisphere w >= 0.
Quat quat_from_matrix(const Mat3& R);
/// \brief Rotation matrix of q; q is normalised first (it must not be zero).
Mat3 matrix_from_quat(const Quat& q);
Quat quat_multiply(const Quat& a, const Quat& b);
Quat quat_conjugate(const Quat& q);

/// \brief (roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll); at gimbal lock roll = 0.
Vec3 euler_from_matrix(const Mat3& R);
Mat3 matrix_from_euler(const Vec3& roll_pitch_yaw);

/// \brief Axis-angle of R, angle in [0, pi]; the axis is (1, 0, 0) when the angle is ~0.
AxisAngle axis_angle_from_matrix(const Mat3& R);
/// \brief Rotation of an axis-angle; the axis is normalised (a zero axis gives identity).
Mat3 matrix_from_axis_angle(const AxisAngle& aa);

/// \brief log map SO(3) -> R^3: rotation vector with norm in [0, pi].
Vec3 log_so3(const Mat3& R);
/// \brief exp map R^3 -> SO(3).
Mat3 exp_so3(const Vec3& rotation_vector);

/// \brief Vector part of the quaternion logarithm ln(q) of a unit quaternion:
/// axis * (angle / 2) for q = (cos(angle/2), sin(angle/2) axis).
Vec3 quat_log(const Quat& q);

/// \brief The paper's quaternion displacement distance (§IV-A):
///   d(R1, R2) = min( ||ln(R1^-1 R2)^v||^2 , ||ln(R1^-1 (-R2))^v||^2 ).
/// It equals (theta / 2)^2 where theta in [0, pi] is the angle of R1^-1 R2,
/// and is the same for q and -q.
double quat_displacement_distance(const Quat& q1, const Quat& q2);
/// \brief The same distance from rotation matrices.
double rotation_distance(const Mat3& R1, const Mat3& R2);
/// \brief Angle theta in [0, pi] of the rotation R1^-1 R2.
double rotation_angle(const Mat3& R1, const Mat3& R2);

/// \brief The upright look-at frame: z along forward, y (image right)
/// horizontal, x (image up) pointing up. forward must not be vertical or zero.
Mat3 look_at_rotation(const Vec3& forward);

/// \brief Skew-symmetric matrix [v]x with [v]x w = v x w.
Mat3 skew(const Vec3& v);

}  // namespace lookat::geometry
