// Non-linear polish of a relative pose on its inlier correspondences: OpenCV's RANSAC
// returns the pose of its best minimal sample, which a least-squares polish on all inliers
// improves (COLMAP and PoseLib do the same).
#pragma once

#include <Eigen/Core>

namespace matchloc {

struct RelativePose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // x_b = R x_a + t
  Eigen::Vector3d t = Eigen::Vector3d::UnitZ();     // unit length
};

// Correspondences a.col(i) <-> b.col(i) in homogeneous normalised camera coordinates (x, y, 1).
struct Rays {
  Eigen::Matrix3Xd a, b;
  Eigen::Index size() const { return a.cols(); }
};

Eigen::Matrix3d essential_matrix(const RelativePose& pose);

// Signed Sampson distances of the correspondences to the epipolar geometry of E, in normalised
// units (pixels / focal length).
Eigen::ArrayXd sampson_distances(const Eigen::Matrix3d& E, const Rays& rays);

// Minimises sum rho(sampson^2) over R and the direction of t with Levenberg-Marquardt, where
// rho is the Cauchy loss of scale loss_scale (normalised units) so that the occasional outlier
// among the inliers does not pull the pose. Returns the polished pose, or the start when there
// are too few correspondences or no step improves it.
// The cost that polish_relative_pose minimises, sum rho(sampson^2) with the Cauchy loss of
// scale loss_scale: the evidence a measured pose carries of how well it explains its inliers.
double robust_sampson_cost(const RelativePose& pose, const Rays& rays, double loss_scale);

RelativePose polish_relative_pose(const RelativePose& start, const Rays& rays, double loss_scale,
                                  int max_iterations = 30);

}  // namespace matchloc
