// The pose representation the refiner is trained on: 7 numbers [tx, ty, tz, qw, qx, qy, qz]
// (translation, then a unit quaternion with its scalar part FIRST: w, x, y, z) of the relative
// pose camera_b_from_camera_a (core/pose.h: x_b = R x_a + t), and the conversions to and from
// Eigen rotation matrices and Pose. Plain C++ (Eigen).
#pragma once

#include <Eigen/Core>
#include <array>

#include "core/pose.h"

namespace matchloc::stage2 {

// [tx, ty, tz, qw, qx, qy, qz] of camera_b_from_camera_a.
using PoseVector = std::array<double, 7>;

// Unit quaternion (w, x, y, z) of a rotation matrix, with w >= 0 (the sign the log-scalar mode
// of the refiner can represent; q and -q are the same rotation).
Eigen::Vector4d quaternion_wxyz_from_rotation(const Eigen::Matrix3d& R);
// Rotation matrix of a quaternion (w, x, y, z); normalised first. InputError for a zero vector.
Eigen::Matrix3d rotation_from_quaternion_wxyz(const Eigen::Vector4d& wxyz);

PoseVector pose_vector_from_pose(const Pose& camera_b_from_camera_a);
Pose pose_from_pose_vector(const PoseVector& vector);

}  // namespace matchloc::stage2
