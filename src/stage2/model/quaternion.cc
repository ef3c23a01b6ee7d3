#include "stage2/model/quaternion.h"

#include <Eigen/Geometry>

#include "core/error.h"

namespace matchloc::stage2 {

Eigen::Vector4d quaternion_wxyz_from_rotation(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  const double sign = q.w() < 0 ? -1.0 : 1.0;
  return sign * Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

Eigen::Matrix3d rotation_from_quaternion_wxyz(const Eigen::Vector4d& wxyz) {
  const double norm = wxyz.norm();
  if (!(norm > 0)) throw InputError("", "a quaternion of length 0 is no rotation");
  const Eigen::Vector4d unit = wxyz / norm;
  return Eigen::Quaterniond(unit[0], unit[1], unit[2], unit[3]).toRotationMatrix();
}

PoseVector pose_vector_from_pose(const Pose& camera_b_from_camera_a) {
  const Eigen::Vector4d q = quaternion_wxyz_from_rotation(camera_b_from_camera_a.R);
  const Eigen::Vector3d& t = camera_b_from_camera_a.t;
  return {t[0], t[1], t[2], q[0], q[1], q[2], q[3]};
}

Pose pose_from_pose_vector(const PoseVector& vector) {
  Pose pose;
  pose.t = Eigen::Vector3d(vector[0], vector[1], vector[2]);
  pose.R =
      rotation_from_quaternion_wxyz(Eigen::Vector4d(vector[3], vector[4], vector[5], vector[6]));
  return pose;
}

}  // namespace matchloc::stage2
