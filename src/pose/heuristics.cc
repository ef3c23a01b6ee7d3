#include "pose/heuristics.h"

#include <cmath>

#include "core/error.h"

namespace matchloc {
namespace {

// In the order of the enums.
constexpr const char* kScaleSourceNames[] = {"const", "speed", "ground", "auto"};
constexpr const char* kScaleOriginNames[] = {"const",   "speed",        "ground",
                                             "carried", "recent_speed", "sequence_speed"};
constexpr const char* kPathNames[] = {"essential", "stationary", "no_overlap", "degenerate"};

}  // namespace

ScaleSource parse_scale_source(const std::string& name) {
  for (int i = 0; i < 4; ++i) {
    if (name == kScaleSourceNames[i]) return static_cast<ScaleSource>(i);
  }
  throw InputError("--scale-source",
                   "unknown scale source '" + name + "' (known: const, speed, ground, auto)");
}

std::string to_string(ScaleSource source) { return kScaleSourceNames[static_cast<int>(source)]; }
std::string to_string(ScaleOrigin origin) { return kScaleOriginNames[static_cast<int>(origin)]; }
std::string to_string(PosePath path) { return kPathNames[static_cast<int>(path)]; }

void NoOverlapOptions::validate() const {
  if (!(axis.norm() > 0) || !(heading.norm() > 0))
    throw InputError("--no-overlap-axis", "the no-overlap axis and heading must be non-zero");
  if (!std::isfinite(angle)) throw InputError("no-overlap options", "the angle must be finite");
}

void HeuristicOptions::validate() const {
  no_overlap.validate();
  if (!(constant_m >= 0))
    throw InputError("--scale", "the constant magnitude must not be negative");
  if (scale_source == ScaleSource::speed && !(speed_mps > 0 && std::isfinite(speed_mps)))
    throw InputError("--speed", "the speed must be positive when the scale comes from it");
  if (!(speed_mps >= 0 && std::isfinite(speed_mps)))
    throw InputError("--speed", "the speed must be a non-negative number of m/s");
}

ScaleOrigin fallback_origin(const HeuristicOptions& options) {
  const bool speed = options.scale_source == ScaleSource::speed ||
                     (options.scale_source == ScaleSource::automatic && options.speed_mps > 0);
  return speed ? ScaleOrigin::speed : ScaleOrigin::constant;
}

double translation_magnitude(double dt, const HeuristicOptions& options) {
  if (fallback_origin(options) == ScaleOrigin::constant) return options.constant_m;
  if (!std::isfinite(dt) || dt < 0)
    throw InputError("frame timestamps", "a pair's time interval must be finite and >= 0, it is " +
                                             std::to_string(dt) + " s");
  return options.speed_mps * dt;
}

PairPose apply_heuristics(const TwoViewResult& measured, double dt,
                          const HeuristicOptions& options) {
  options.validate();
  PairPose result;
  result.scale_origin = fallback_origin(options);
  const double magnitude = translation_magnitude(dt, options);
  if (measured.geometry && measured.geometry->model == GeometryModel::stationary) {
    result.path = PosePath::stationary;
    result.pose.R = measured.geometry->R;
  } else if (measured.geometry) {
    result.path = PosePath::essential;
    result.pose.R = measured.geometry->R;
    result.pose.t = magnitude * measured.geometry->direction;
  } else {
    result.path = measured.failure == MeasurementFailure::no_overlap ? PosePath::no_overlap
                                                                     : PosePath::degenerate;
    result.pose.R = rotation_about(options.no_overlap.axis, options.no_overlap.angle);
    // Camera b's centre c lies ahead of a; t = -R c in the b_from_a convention.
    result.pose.t = -(result.pose.R * (magnitude * options.no_overlap.heading.normalized()));
  }
  return result;
}

}  // namespace matchloc
