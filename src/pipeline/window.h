// pipeline: the window of recent frames that the stages after the two-view estimate work on
// (the heuristics, the scale, the refiner, the bundle adjustment), and the one interface they
// share. A stage gets the window and amends the relative poses of the pairs still in it; the
// frame loop owns the order of the stages and nothing else.
#pragma once

#include <cstddef>
#include <deque>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ba/bundle_adjustment.h"
#include "ba/carried_scale.h"
#include "ba/ground_plane.h"
#include "core/camera.h"
#include "matching/matcher.h"
#include "pose/heuristics.h"
#include "pose/two_view.h"

namespace matchloc {

struct WindowFrame {
  std::size_t index = 0;  // into the sequence
  double timestamp = 0;
  cv::Mat gray;
  std::shared_ptr<const FrameFeatures> features;
};

struct PairTimings {
  double decode_ms = 0, features_ms = 0, match_ms = 0;  // for the new frame `to`
  double estimate_ms = 0;                               // the two-view estimate
  double stages_ms = 0;                                 // every stage after it
};

// One pair of consecutive usable frames: what was measured, the pose it was given and how.
struct PairReport {
  std::size_t from = 0, to = 0;  // frame indices into the sequence
  double dt = 0;
  bool gap = false;  // dt above the threshold or a skipped frame in between
  TwoViewResult two_view;
  PairPose pose;                        // camera_to_from_camera_from, as the stages left it
  std::vector<std::string> amended_by;  // the stages after the heuristics that changed it
  // The scale stage's evidence, where it looked (pipeline/scale_stage.h).
  std::optional<GroundPlaneFit> ground;
  std::optional<CarriedScale> carried;
  // The bundle adjustment of the window this pair entered (pipeline/bundle_stage.h).
  std::optional<BundleAdjustmentSummary> bundle;
  PairTimings timings;
};

struct WindowPair {
  PairReport report;
  std::vector<Match> matches;  // kept while the pair is in the window (tracks, refiner)
};

// The last `capacity` frames and the pairs between them: pairs()[k] joins frames()[k] and
// frames()[k + 1].
class FrameWindow {
 public:
  explicit FrameWindow(std::size_t capacity);  // at least 2 frames; std::invalid_argument else

  // The first frame of the sequence, with no pair.
  void start(WindowFrame frame);
  // The next frame and the pair joining it to the newest one. Returns the pair that left the
  // window, whose pose no stage will change again.
  std::optional<PairReport> push(WindowFrame frame, WindowPair pair);
  // The pairs still in the window, oldest first, emptying it (at the end of a sequence).
  std::vector<PairReport> drain();

  const std::deque<WindowFrame>& frames() const { return frames_; }
  std::deque<WindowPair>& pairs() { return pairs_; }
  const std::deque<WindowPair>& pairs() const { return pairs_; }
  std::size_t capacity() const { return capacity_; }

 private:
  std::size_t capacity_;
  std::deque<WindowFrame> frames_;
  std::deque<WindowPair> pairs_;
};

// A step after the two-view estimate. process() runs once each time a pair enters the window
// (it is pairs().back()) and may amend the pose of any pair still in the window; a stage that
// changes a pose adds its name() to that pair's amended_by.
class PairStage {
 public:
  virtual ~PairStage() = default;
  virtual std::string name() const = 0;
  virtual void process(FrameWindow& window, const Camera& camera) const = 0;
};

// The heuristics as the first stage: the measured geometry with its magnitude, or where
// nothing was measured the pose its evidence points to, from the pairs before it in the window
// (decide_unmeasured in pose/heuristics.h; the paper's pi under NoOverlapPolicy::paper); and
// a turn continued across the pair before, revised from the rates on both sides of it
// (interpolate_turn).
class HeuristicStage final : public PairStage {
 public:
  explicit HeuristicStage(const HeuristicOptions& options);
  std::string name() const override { return "heuristics"; }
  void process(FrameWindow& window, const Camera& camera) const override;
  // The frames the window must hold for the evidence: the new pair, the one before it and
  // the turn's pairs.
  std::size_t window_frames() const;

 private:
  HeuristicOptions options_;
};

}  // namespace matchloc
