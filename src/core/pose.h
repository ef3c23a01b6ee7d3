#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace matchloc {

// The one pi of the project.
inline constexpr double kPi = 3.14159265358979323846;

// A rigid transform b_from_a: x_b = R * x_a + t, the convention of OpenCV's R|t (camera from
// world) and of recoverPose (second camera from first). R is used as stored: readers do not
// re-orthonormalise, so evaluation reproduces tools that use file matrices verbatim.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  static Pose identity() { return {}; }
  static Pose from_matrix(const Eigen::Matrix4d& T);
  Eigen::Matrix4d matrix() const;

  // Inverse by transpose ([R^T, -R^T t]), exact for rotations and what evo does for the
  // slightly non-orthonormal matrices of KITTI files.
  Pose inverse() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return R * x + t; }
  // (c_from_b * b_from_a) = c_from_a.
  Pose operator*(const Pose& b_from_a) const;

  Eigen::Quaterniond quaternion() const { return Eigen::Quaterniond(R).normalized(); }
  static Pose from_quaternion(const Eigen::Quaterniond& q, const Eigen::Vector3d& t);

  bool all_finite() const { return R.allFinite() && t.allFinite(); }
};

// Angle of a rotation in radians, from the axis-angle of its (normalised) quaternion; robust
// near 0 and pi where acos((tr R - 1) / 2) loses precision.
double rotation_angle(const Eigen::Matrix3d& R);

// Rotation of `angle` radians about a unit `axis`.
Eigen::Matrix3d rotation_about(const Eigen::Vector3d& axis, double angle);

// A rotation vector (axis times angle, radians) as a matrix, and back (identity <-> zero).
Eigen::Matrix3d rotation_from_vector(const Eigen::Vector3d& w);
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R);

}  // namespace matchloc
