// pose: what the matches of two views say about their relative pose (essential matrix with
// RANSAC or OpenCV's USAC, recoverPose, a non-linear polish; a pure rotation when there is no
// parallax). Only what was measured: the heuristics that stand in where nothing could be
// measured live in heuristics.h.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "matching/matcher.h"
#include "pose/pure_rotation.h"

namespace matchloc {

// ransac: OpenCV's RANSAC (the paper's choice); magsac: USAC_MAGSAC (MAGSAC++); gc-ransac:
// USAC_ACCURATE (GC-RANSAC local optimisation); prosac: USAC_PROSAC, which draws its samples
// from the most confident matches first (PROSAC, the matches ordered by confidence, best
// first), scores by MSAC and stops early after an inner local optimisation.
enum class RobustMethod { ransac, magsac, gc_ransac, prosac };
// "ransac", "magsac", "gc-ransac", "prosac"; throws InputError listing them for any other name.
RobustMethod parse_robust_method(const std::string& name);
std::string to_string(RobustMethod method);

struct RansacOptions {
  RobustMethod method = RobustMethod::ransac;
  double prob = 0.99999;  // the paper's values
  double threshold_px = 0.9;
  int max_iterations = 1000;  // OpenCV's default
  // At most this many of the confident matches, the most confident ones, go to the robust
  // estimator (0: all); its E is then scored, recovered and polished on all of them. The
  // estimator's cost grows with the matches it scores, its accuracy hardly beyond a few hundred.
  int max_sample_matches = 0;
  // Throws InputError naming the option that is out of range.
  void validate() const;
};

// The non-linear polish of R and the direction of t on the inliers (robust Sampson error, see
// relative_pose_polish.h), then once more on every match within widen_factor * threshold.
struct PolishOptions {
  bool enabled = true;
  double widen_factor = 2.0;
  void validate() const;
};

// A pure rotation explaining at least `fraction` of the confident matches within tolerance_px
// means no parallax (a stop): the pair gets that rotation instead of an essential matrix it
// cannot define.
struct StationaryOptions {
  bool enabled = true;
  double tolerance_px = 1.5;
  double fraction = 0.7;
  void validate() const;
};

struct TwoViewOptions {
  RansacOptions ransac;
  PolishOptions polish;
  StationaryOptions stationary;
  float min_confidence = 0.5f;     // a match counts as confident at or above this
  int min_confident_matches = 30;  // fewer: the pair has no overlap, nothing is measured
  int min_inliers = 8;             // fewer after estimation: the geometry is degenerate
  void validate() const;
};

// What the matches determined. essential: R and the unit direction of t from E; stationary: a
// pure rotation with no translation.
enum class GeometryModel { essential, stationary };
std::string to_string(GeometryModel model);

struct MeasuredGeometry {
  GeometryModel model = GeometryModel::essential;
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();  // of the polished pose; zero when stationary
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit t (b_from_a); zero when stationary
  std::vector<int> inliers;  // indices into the matches given, after the polish
  double cost = 0;           // the polish's final robust cost on those inliers (normalised units)
};

// Why nothing was measured: too few confident matches (no_overlap), or enough of them but no
// essential matrix with enough inliers (degenerate).
enum class MeasurementFailure { none, no_overlap, degenerate };
std::string to_string(MeasurementFailure failure);

struct TwoViewResult {
  int matches = 0, confident = 0;
  // The robust estimator's inliers that pass recoverPose's cheirality check (the pure
  // rotation's inliers when stationary), counted also when too few for a measurement.
  int estimator_inliers = 0;
  std::optional<MeasuredGeometry> geometry;  // empty exactly when failure != none
  MeasurementFailure failure = MeasurementFailure::none;
  // Degenerate pairs: the pure rotation that fits their confident matches best (too few of
  // them for the stationary test), the heuristics' evidence (inlier_indices into the confident
  // matches). Empty otherwise.
  std::optional<PureRotationFit> pure_rotation;
};

// Undistorts the matches with the camera (when it has distortion), tests for a pure rotation,
// else estimates E from the confident matches, recovers R and the direction of t and polishes
// them. Validates the options first.
TwoViewResult estimate_two_view(const std::vector<Match>& matches, const Camera& camera,
                                const TwoViewOptions& options);

}  // namespace matchloc
