#pragma once

#include <Eigen/Core>
#include <vector>

namespace matchloc {

// A rotation-only model of two views: ray_b ~ R ray_a, which holds when the camera did not move
// (a vehicle at a stop) or every point is far away. Such pairs have no parallax, so the
// essential matrix is undefined for them; fitting this model first tells them apart.
struct PureRotationFit {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  int inliers = 0;
  std::vector<int> inlier_indices;  // columns of the rays within the tolerance of R
};

// RANSAC over two-ray samples (Kabsch) with a fixed seed, so results repeat, then a refit on the
// inliers. rays_a/rays_b: 3xN normalised camera coordinates (z = 1) of the same points;
// tolerance in the same units (pixels / focal length).
PureRotationFit fit_pure_rotation(const Eigen::Matrix3Xd& rays_a, const Eigen::Matrix3Xd& rays_b,
                                  double tolerance, int iterations = 200);

}  // namespace matchloc
