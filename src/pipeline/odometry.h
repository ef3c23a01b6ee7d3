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
#include "matchers/factory.h"
#include "pose/two_view.h"

namespace matchloc {

struct OdometryOptions {
  std::string matcher = "sift";
  MatcherOptions matcher_options;
  PoseOptions pose;
  bool detect_static_regions = true;
  std::string mask_path;         // manual mask: non-zero where features are allowed
  std::optional<cv::Rect> crop;  // features only inside this rectangle (pixel coordinates kept)
  double gap_threshold_s = 5.0;  // a pair longer than this is flagged as a gap
  // Called after each pair with (pairs done, pairs total).
  std::function<void(std::size_t, std::size_t)> on_progress;
};

struct PairReport {
  std::size_t from = 0, to = 0;  // frame indices into the sequence
  double dt = 0;
  bool gap = false;  // dt above the threshold or a skipped frame in between
  TwoViewResult geometry;
  double decode_ms = 0, features_ms = 0, match_ms = 0;  // for the new frame `to`
};

struct OdometryResult {
  Trajectory trajectory;                 // world_from_camera, world = first usable camera
  std::vector<std::size_t> frame_index;  // sequence frame of each trajectory pose
  std::vector<PairReport> pairs;
  std::vector<std::string> warnings;  // skipped frames and the like, one line each
  double static_fraction = 0;         // share of the image masked as static
};

// Throws InputError when the sequence has fewer than two frames, the mask file is unusable or
// no two frames can be decoded; a single unreadable frame is skipped with a warning.
OdometryResult run_odometry(const io::Sequence& sequence, const OdometryOptions& options);

}  // namespace matchloc
