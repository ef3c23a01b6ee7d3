// pipeline: the bundle adjustment of the newest frames as the last stage (ba/bundle_adjustment.h):
// tracks through the window's inlier matches, the frames' poses and the points adjusted
// together, and the relative poses it gives replacing the pairs' two-view ones. Each pair's
// length as the scale stage left it is a prior (the ground plane's metres carry into the
// adjustment); a pose that no match supports is held by a prior on it. The same adjustment over
// every pair of a sequence at its end is --ba full (adjust_sequence).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "ba/bundle_adjustment.h"
#include "ba/tracks.h"
#include "pipeline/window.h"

namespace matchloc {

// off: the two-view poses; window: the last window_frames frames adjusted as each frame arrives;
// full: the window's adjustments, then the whole sequence adjusted at once when it ends (offline:
// the poses streamed before the end change).
enum class BundleMode { off, window, full };
// "off", "window", "full"; throws InputError listing them for any other name.
BundleMode parse_bundle_mode(const std::string& name);
std::string to_string(BundleMode mode);

struct BundleOptions {
  // window where the build has Ceres (bundle_adjustment_available), else off.
  BundleMode mode = bundle_adjustment_available() ? BundleMode::window : BundleMode::off;
  std::size_t window_frames = 5;  // at least 3: two pairs
  // solver.max_points is a window's; the whole sequence's takes as many a pair.
  BundleAdjustmentOptions solver;
  // The whole sequence's solve (full), which starts further from its minimum than a window's
  // (KITTI 07: 15 iterations at 1 Hz, 27 at 10 Hz).
  int sequence_max_iterations = 50;
  TriangulationOptions triangulation;  // of the tracks, in every frame that sees them
  // The priors on the poses no match supports: the no-overlap and degenerate heuristics'
  // rotation (radians) and translation (relative to its length), a stationary pair's
  // translation (metres).
  double heuristic_rotation_sigma = 0.2, heuristic_translation_sigma = 0.5;
  double stationary_translation_sigma_m = 0.05;
  // A measured pair on fewer than weak_pair_inliers inliers is held by a prior on its two-view
  // pose (rotation in radians; translation as its length prior's sigma): its few points leave
  // it free to trade rotation for direction with the rest of the window (demo seed 1's 10.8 s
  // gap, 18 inliers: 1.8 degrees and 0.6 degree off straight ahead measured, 4.7 and 20 after
  // the adjustment, truth 0.3 and straight).
  int weak_pair_inliers = 20;
  double weak_pair_rotation_sigma = 0.01;
  // Throws InputError naming the option that is out of range, and for the window mode in a
  // build without Ceres.
  void validate() const;
};

// Adjusts `pairs` (consecutive, oldest first, each with the matches its inliers index into)
// together, from the first pair's first frame: their relative poses are replaced where the solve
// is usable, and each adjusted pair is marked amended by "ba". At most max_points tracks and
// max_iterations (the solver's own are a window's).
BundleAdjustmentSummary adjust_pairs(const std::vector<PairReport*>& pairs,
                                     const std::vector<const std::vector<Match>*>& matches,
                                     const Camera& camera, const BundleOptions& options,
                                     std::size_t max_points, int max_iterations);

// --ba full: all of a sequence's pairs (matches[k] pairs[k]'s) adjusted at once when it ends,
// with as many tracks a pair as a window's adjustment and sequence_max_iterations.
BundleAdjustmentSummary adjust_sequence(std::vector<PairReport>& pairs,
                                        const std::vector<std::vector<Match>>& matches,
                                        const Camera& camera, const BundleOptions& options);

class BundleStage final : public PairStage {
 public:
  explicit BundleStage(const BundleOptions& options);  // validates them
  std::string name() const override { return "ba"; }
  void process(FrameWindow& window, const Camera& camera) const override;

 private:
  BundleOptions options_;
};

}  // namespace matchloc
