// pose: the paper's heuristics, applied after the measurement: a translation magnitude that no
// image pair gives (a constant, or speed * dt), and a rotation of pi for pairs where nothing
// could be measured. Each pair records which rule made its pose.
#pragma once

#include <string>

#include "core/pose.h"
#include "pose/two_view.h"

namespace matchloc {

// Where a pair's translation magnitude comes from: a constant per pair (the paper's 10 m), or a
// known speed times the pair's time interval.
enum class ScaleSource { constant, speed };
// "const", "speed"; throws InputError listing them for any other name.
ScaleSource parse_scale_source(const std::string& name);
std::string to_string(ScaleSource source);

// The no-overlap heuristic: a rotation of `angle` about this camera axis (camera y for a
// normally mounted camera, camera x for one mounted on its side); camera b's centre is put the
// translation magnitude ahead of camera a along `heading` (camera a's frame; its optical axis by
// default: the vehicle keeps driving while it turns around).
struct NoOverlapOptions {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();
  double angle = kPi;
  Eigen::Vector3d heading = Eigen::Vector3d::UnitZ();
  void validate() const;
};

struct HeuristicOptions {
  ScaleSource scale_source = ScaleSource::constant;
  double constant_m = 10.0;  // ScaleSource::constant
  double speed_mps = 0.0;    // ScaleSource::speed; must then be positive
  NoOverlapOptions no_overlap;
  // Throws InputError naming the option that is out of range.
  void validate() const;
};

// How a pair's pose was produced: from the essential matrix; a pure rotation with no
// translation (stationary); or the rotation heuristic because too few matches were confident
// (no_overlap) or because they admit no essential matrix with enough inliers (degenerate).
enum class PosePath { essential, stationary, no_overlap, degenerate };
std::string to_string(PosePath path);

struct PairPose {
  Pose pose;  // camera_b_from_camera_a
  PosePath path = PosePath::degenerate;
  ScaleSource scale_source = ScaleSource::constant;  // of the magnitude, where one was applied
};

// The translation magnitude of a pair dt seconds apart. Throws InputError when the speed is used
// and dt is negative or not finite.
double translation_magnitude(double dt, const HeuristicOptions& options);

// The measured geometry with the magnitude applied, or the no-overlap heuristic where nothing
// was measured. Validates the options first.
PairPose apply_heuristics(const TwoViewResult& measured, double dt,
                          const HeuristicOptions& options);

}  // namespace matchloc
