// ba: bundle adjustment of a window of frames (Ceres, behind this plain header): the frames'
// poses and the tracks' points moved together to minimise the reprojection error under a
// robust loss, with the first frame held fixed, each pair's metric length (the scale stage's)
// as a prior that fixes the scale, and the poses that no match supports (a heuristic's, a
// stationary pair's translation) held by a prior on their relative pose.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "ba/tracks.h"
#include "core/pose.h"

namespace matchloc {

// Whether this build has the bundle adjustment (Ceres); adjust_bundle throws without it.
bool bundle_adjustment_available();

struct BundleAdjustmentOptions {
  double loss_px = 1.0;          // the Cauchy loss's scale on the reprojection error
  int max_iterations = 10;       // Levenberg-Marquardt
  std::size_t max_points = 600;  // the longest tracks, then the best triangulated
  double length_sigma = 0.10;    // of a pair's length prior, relative to the length
  double min_length_sigma_m = 0.05;
  int threads = 1;
  // Throws InputError naming the option that is out of range.
  void validate() const;
};

// A prior on the relative pose of frames `from` and `from + 1` (b_from_a), for the pairs whose
// pose no match supports: rotation in radians, translation in metres.
struct RelativePosePrior {
  std::size_t from = 0;
  Pose b_from_a;
  double rotation_sigma = 0.1, translation_sigma_m = 1.0;
};

// A prior on the distance between the centres of frames `from` and `from + 1`.
struct LengthPrior {
  std::size_t from = 0;
  double length_m = 0, sigma_m = 0.1;
};

struct BundleProblem {
  std::vector<Pose> camera_from_world;  // per frame; the first one stays fixed
  std::vector<Track> tracks;            // the triangulated ones take part
  std::vector<RelativePosePrior> relative_priors;
  std::vector<LengthPrior> length_priors;
  double focal_px = 1;  // normalised errors to pixels
};

// What the adjustment did: the robust reprojection RMS before and after, over the same
// observations.
struct BundleAdjustmentSummary {
  std::size_t points = 0, observations = 0;
  double initial_rms_px = 0, final_rms_px = 0;
  int iterations = 0;
  bool usable = false;  // the solver ended in a usable state
};

// Adjusts problem.camera_from_world and the points of the tracks that take part, in place
// (nothing changes unless the solve is usable). std::invalid_argument for a track or prior
// naming a frame outside the problem; std::logic_error without Ceres.
BundleAdjustmentSummary adjust_bundle(BundleProblem& problem,
                                      const BundleAdjustmentOptions& options);

}  // namespace matchloc
