// pipeline: the bundle adjustment of the newest frames as the last stage (ba/bundle_adjustment.h):
// tracks through the window's inlier matches, the frames' poses and the points adjusted
// together, and the relative poses it gives replacing the pairs' two-view ones. Each pair's
// length as the scale stage left it is a prior (the ground plane's metres carry into the
// adjustment); a pose that no match supports is held by a prior on it.
#pragma once

#include <cstddef>
#include <string>

#include "ba/bundle_adjustment.h"
#include "ba/tracks.h"
#include "pipeline/window.h"

namespace matchloc {

// off: the two-view poses; window: the last window_frames frames adjusted as each frame arrives.
enum class BundleMode { off, window };
// "off", "window"; throws InputError listing them for any other name.
BundleMode parse_bundle_mode(const std::string& name);
std::string to_string(BundleMode mode);

struct BundleOptions {
  // window where the build has Ceres (bundle_adjustment_available), else off.
  BundleMode mode = bundle_adjustment_available() ? BundleMode::window : BundleMode::off;
  std::size_t window_frames = 5;  // at least 3: two pairs
  BundleAdjustmentOptions solver;
  TriangulationOptions triangulation;  // of the tracks, in every frame that sees them
  // The priors on the poses no match supports: the no-overlap and degenerate heuristics'
  // rotation (radians) and translation (relative to its length), a stationary pair's
  // translation (metres).
  double heuristic_rotation_sigma = 0.2, heuristic_translation_sigma = 0.5;
  double stationary_translation_sigma_m = 0.05;
  // Throws InputError naming the option that is out of range, and for the window mode in a
  // build without Ceres.
  void validate() const;
};

class BundleStage final : public PairStage {
 public:
  explicit BundleStage(const BundleOptions& options);  // validates them
  std::string name() const override { return "ba"; }
  void process(FrameWindow& window, const Camera& camera) const override;

 private:
  BundleOptions options_;
};

}  // namespace matchloc
