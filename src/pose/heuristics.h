// pose: the paper's heuristics, applied after the measurement: a translation magnitude that no
// image pair gives (a constant, or speed * dt), and a rotation of pi for pairs where nothing
// could be measured. Each pair records which rule made its pose.
#pragma once

#include <string>

#include "core/pose.h"
#include "pose/two_view.h"

namespace matchloc {

// Where a run takes its pairs' translation magnitudes from: a constant per pair (the paper's
// 10 m); a known speed times the pair's time interval; the ground plane under a camera of known
// height where it is seen confidently, else the constant; or automatic: the ground plane where
// confident, else the scale carried over from the pair before, else the speed where one is
// given, else the constant. The heuristics apply the fallback; the scale stage (pipeline/
// scale_stage.h) the ground plane and the carried scale.
enum class ScaleSource { constant, speed, ground, automatic };
// "const", "speed", "ground", "auto"; throws InputError listing them for any other name.
ScaleSource parse_scale_source(const std::string& name);
std::string to_string(ScaleSource source);

// Where one pair's magnitude came from: "const", "speed", "ground", "carried" (ratios of shared
// points from pairs that see the ground), "recent_speed" (no ground plane within reach: the last
// metric length, carried by a ratio where one was measured, else its speed times dt),
// "sequence_speed" (no ground plane reaches it over the whole sequence, after a stop say: the
// sequence's median metric speed times dt, shaped by the ratios measured around it).
enum class ScaleOrigin { constant, speed, ground, carried, recent_speed, sequence_speed };
std::string to_string(ScaleOrigin origin);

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
  // ScaleSource::speed: must be positive. automatic: the fallback where positive (0: no speed
  // is known).
  double speed_mps = 0.0;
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
  ScaleOrigin scale_origin = ScaleOrigin::constant;  // of the magnitude, where one was applied
};

// Where the fallback magnitude of a pair comes from: the speed for ScaleSource::speed, and for
// automatic when a speed is given; the constant otherwise.
ScaleOrigin fallback_origin(const HeuristicOptions& options);

// The fallback translation magnitude of a pair dt seconds apart. Throws InputError when the
// speed is used and dt is negative or not finite.
double translation_magnitude(double dt, const HeuristicOptions& options);

// The measured geometry with the magnitude applied, or the no-overlap heuristic where nothing
// was measured. Validates the options first.
PairPose apply_heuristics(const TwoViewResult& measured, double dt,
                          const HeuristicOptions& options);

}  // namespace matchloc
