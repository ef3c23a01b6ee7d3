// pose: relative pose of two views from matches (essential matrix with RANSAC or OpenCV's USAC,
// recoverPose) and the paper's heuristics for scale and for pairs without overlap.
#pragma once

#include <string>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "matching/matcher.h"

namespace matchloc {

enum class RobustMethod { ransac, magsac, gc_ransac };
RobustMethod parse_robust_method(const std::string& name);  // "ransac", "magsac", "gc-ransac"
std::string to_string(RobustMethod method);

struct PoseOptions {
  RobustMethod method = RobustMethod::ransac;
  double prob = 0.99999;     // the paper's values
  double threshold_px = 0.9;
  float min_confidence = 0.5f;  // a match counts as confident at or above this
  int min_confident_matches = 30;  // fewer: the pair has no overlap, use the rotation heuristic
  // Translation magnitude: fixed_translation_m, or speed_mps * dt when speed_mps > 0.
  double fixed_translation_m = 10.0;
  double speed_mps = 0.0;
  // No-overlap heuristic: rotation of no_overlap_angle about this camera axis (camera y for a
  // normally mounted camera, camera x for one mounted on its side), no translation direction.
  Eigen::Vector3d no_overlap_axis = Eigen::Vector3d::UnitY();
  double no_overlap_angle = 3.14159265358979323846;
};

// How a pair's pose was produced.
enum class PosePath { essential, no_overlap, degenerate };
std::string to_string(PosePath path);

struct TwoViewResult {
  Pose pose;  // camera_b_from_camera_a with the heuristic translation magnitude applied
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit translation from the geometry
  int matches = 0, confident = 0, inliers = 0;
  PosePath path = PosePath::degenerate;
  double estimate_ms = 0;
};

// Undistorts the matches with the camera (when it has distortion), estimates E, recovers R and
// the direction of t, and applies the heuristics. dt is the pair's time interval in seconds.
TwoViewResult estimate_two_view(const std::vector<Match>& matches, const Camera& camera,
                                double dt, const PoseOptions& options);

}  // namespace matchloc
