// pose: points of a measured pair in 3-D. The inliers of an essential-matrix geometry,
// triangulated in camera a with the measured R and unit direction (the baseline is 1: metres
// only once a scale is known), kept when the geometry supports them. Used by the triangulated
// depth maps (depth/) and by the scale estimators (ba/).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/camera.h"
#include "matching/matcher.h"
#include "pose/two_view.h"

namespace matchloc {

// Pixels to undistorted normalised camera coordinates (z = 1).
std::vector<cv::Point2f> undistorted(const std::vector<cv::Point2f>& pixels, const Camera& camera);

struct TriangulationOptions {
  double max_reprojection_px = 2.0;  // in both images
  double min_parallax_deg = 0.5;     // the rays' angle; smaller: the depth is mostly noise
  void validate() const;
};

struct TriangulatedMatch {
  int match = 0;          // index into the matches
  Eigen::Vector3d point;  // camera a's frame, baseline 1
  double parallax_deg = 0;
};

// The inliers of `geometry` triangulated (linear, in undistorted normalised coordinates), kept
// when in front of both cameras, reprojecting within max_reprojection_px in both images and seen
// with at least min_parallax_deg of parallax. Empty for a stationary geometry (no baseline).
// Throws std::invalid_argument for an inlier index outside the matches.
std::vector<TriangulatedMatch> triangulate_inliers(const std::vector<Match>& matches,
                                                   const MeasuredGeometry& geometry,
                                                   const Camera& camera,
                                                   const TriangulationOptions& options = {});

}  // namespace matchloc
