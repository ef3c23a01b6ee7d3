#include "core/pose.h"

#include <cmath>

namespace matchloc {

Pose Pose::from_matrix(const Eigen::Matrix4d& T) {
  Pose pose;
  pose.R = T.topLeftCorner<3, 3>();
  pose.t = T.topRightCorner<3, 1>();
  return pose;
}

Eigen::Matrix4d Pose::matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = t;
  return T;
}

Pose Pose::inverse() const {
  Pose inv;
  inv.R = R.transpose();
  inv.t = -(inv.R * t);
  return inv;
}

Pose Pose::operator*(const Pose& b_from_a) const {
  Pose c_from_a;
  c_from_a.R = R * b_from_a.R;
  c_from_a.t = R * b_from_a.t + t;
  return c_from_a;
}

Pose Pose::from_quaternion(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  Pose pose;
  pose.R = q.normalized().toRotationMatrix();
  pose.t = t;
  return pose;
}

double rotation_angle(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(R).normalized();
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

Eigen::Matrix3d rotation_about(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

Eigen::Matrix3d rotation_from_vector(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  return angle > 0 ? rotation_about(w, angle) : Eigen::Matrix3d::Identity();
}

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace matchloc
