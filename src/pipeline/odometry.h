// pipeline: the frame loop of stage 1. Decodes each frame once, masks static regions, prepares
// matcher features once per frame, estimates each consecutive pair and composes the trajectory.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/trajectory.h"
#include "io/sequence.h"
#include "matching/matcher.h"
#include "pipeline/scale_stage.h"
#include "pipeline/window.h"

namespace matchloc {

// Where features may be found: a manual mask, a crop, and the static regions (the vehicle's own
// body) detected over frames sampled across the sequence.
struct MaskOptions {
  bool detect_static_regions = true;
  std::string mask_path;         // manual mask: non-zero where features are allowed
  std::optional<cv::Rect> crop;  // features only inside this rectangle (pixel coordinates kept)
};

struct OdometryOptions {
  TwoViewOptions two_view;
  HeuristicOptions heuristics;
  ScaleOptions scale;  // with heuristics.scale_source ground or automatic
  // The camera's mount, over the sequence camera's own (camera.json "mount"); the ground scale
  // source needs one of them.
  std::optional<CameraMount> mount;
  MaskOptions mask;
  double gap_threshold_s = 5.0;  // a pair longer than this is flagged as a gap
  // Frames the stages see (2: the newest pair only); at least scale.window_frames with the
  // automatic scale source, which solves the lengths over its window.
  std::size_t window_frames = 2;
  // Called after each pair with (pairs done, pairs total).
  std::function<void(std::size_t, std::size_t)> on_progress;
  // Called once per pair as it enters the window, measured and before any stage, while both of
  // its frames are held: to look at what the pair rests on (its matches over the two images)
  // without keeping every frame for the end of the run.
  std::function<void(const WindowFrame& from, const WindowFrame& to, const WindowPair& pair)>
      on_pair_measured;
  // Throws InputError naming the option that is out of range.
  void validate() const;
};

struct OdometryResult {
  Trajectory trajectory;                 // world_from_camera, world = first usable camera
  std::vector<std::size_t> frame_index;  // sequence frame of each trajectory pose
  std::vector<PairReport> pairs;
  std::vector<std::string> warnings;  // skipped frames and the like, one line each
  double static_fraction = 0;         // share of the image masked as static
};

// Stage 1 over a sequence with a matcher built once by the caller (weights are loaded once per
// process, not per sequence): each new frame is decoded and prepared once, matched against the
// previous one, measured (pose/two_view.h), then given its pose by the heuristics and by the
// scale stage where the scale source asks for it, and by the `stages`, in their order, over a
// window of options.window_frames frames. With the automatic scale source and no `stages`, the
// lengths are solved once more over the whole sequence at its end (ScaleOptions::whole_sequence).
// Throws InputError when the sequence has fewer than two frames, the mask file is unusable, the
// ground scale source has no camera mount, or no two frames can be decoded; a single unreadable
// frame is skipped with a warning.
OdometryResult run_odometry(const io::Sequence& sequence, const Matcher& matcher,
                            const OdometryOptions& options,
                            const std::vector<const PairStage*>& stages = {});

}  // namespace matchloc
