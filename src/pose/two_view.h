// pose: relative pose of two views from matches (essential matrix with RANSAC or OpenCV's USAC,
// recoverPose, a non-linear polish) and the paper's heuristics for scale and for pairs without
// overlap.
#pragma once

#include <string>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "matching/matcher.h"

namespace matchloc {

// ransac: OpenCV's RANSAC (the paper's choice); magsac: USAC_MAGSAC (MAGSAC++); gc-ransac:
// USAC_ACCURATE (GC-RANSAC local optimisation).
enum class RobustMethod { ransac, magsac, gc_ransac };
// "ransac", "magsac", "gc-ransac"; throws InputError listing them for any other name.
RobustMethod parse_robust_method(const std::string& name);
std::string to_string(RobustMethod method);

struct PoseOptions {
  RobustMethod method = RobustMethod::ransac;
  double prob = 0.99999;  // the paper's values
  double threshold_px = 0.9;
  int max_iterations = 1000;  // of the robust estimator (OpenCV's default)
  // Polish R and the direction of t on the inliers (robust Sampson error); see
  // relative_pose_refinement.h.
  bool refine = true;
  float min_confidence = 0.5f;     // a match counts as confident at or above this
  int min_confident_matches = 30;  // fewer: the pair has no overlap, use the rotation heuristic
  int min_inliers = 8;             // fewer after estimation: the geometry is degenerate
  // Translation magnitude: fixed_translation_m, or speed_mps * dt when speed_mps > 0.
  double fixed_translation_m = 10.0;
  double speed_mps = 0.0;
  // No-overlap heuristic: a rotation of no_overlap_angle about this camera axis (camera y for a
  // normally mounted camera, camera x for one mounted on its side). The second camera's centre
  // is put the translation magnitude ahead of the first along no_overlap_heading (camera a's
  // frame; its optical axis by default: the vehicle keeps driving while it turns around).
  Eigen::Vector3d no_overlap_axis = Eigen::Vector3d::UnitY();
  double no_overlap_angle = 3.14159265358979323846;
  Eigen::Vector3d no_overlap_heading = Eigen::Vector3d::UnitZ();
  // Stationary test: when a pure rotation explains at least stationary_fraction of the
  // confident matches within stationary_tolerance_px, the pair has no parallax (a stop) and
  // gets that rotation with no translation, instead of an essential matrix it cannot define.
  double stationary_tolerance_px = 1.5;
  double stationary_fraction = 0.7;
};

// How a pair's pose was produced: from the essential matrix; by the rotation heuristic because
// too few matches were confident (no_overlap) or because the confident matches admit no
// essential matrix with enough inliers (degenerate); or a pure rotation with no translation
// because the matches show no parallax (stationary).
enum class PosePath { essential, no_overlap, degenerate, stationary };
std::string to_string(PosePath path);

struct TwoViewResult {
  Pose pose;  // camera_b_from_camera_a with the heuristic translation magnitude applied
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit translation from the geometry
  int matches = 0, confident = 0, inliers = 0;
  PosePath path = PosePath::degenerate;
  double estimate_ms = 0;
};

// Throws InputError naming the option that is out of range.
void validate(const PoseOptions& options);

// The translation magnitude of a pair dt seconds apart. Throws std::invalid_argument when the
// speed heuristic is on and dt is negative or not finite.
double translation_magnitude(double dt, const PoseOptions& options);

// Undistorts the matches with the camera (when it has distortion), estimates E from the
// confident matches, recovers R and the direction of t, refines them, and applies the
// heuristics. dt is the pair's time interval in seconds. `inliers` counts the robust
// estimator's inliers that pass recoverPose's cheirality check. Validates the options first.
TwoViewResult estimate_two_view(const std::vector<Match>& matches, const Camera& camera, double dt,
                                const PoseOptions& options);

}  // namespace matchloc
