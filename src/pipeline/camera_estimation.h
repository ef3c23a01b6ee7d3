// pipeline: the camera of a sequence whose input gives no focal length (a plain folder of
// images, a video): the first pairs matched and handed to pose/focal_estimation.h.
#pragma once

#include <string>

#include "io/sequence.h"
#include "pipeline/odometry.h"
#include "pose/focal_estimation.h"

namespace matchloc {

struct CameraEstimationOptions {
  // Consecutive pairs (of the frames the run keeps) matched from the first on: enough for the
  // turns that carry the focal length, few enough to cost seconds.
  std::size_t pairs = 10;
  // Where those leave the focal length poorly determined (a straight start, a bonnet that hides
  // the lower image), more pairs up to this many in all, and the estimate made again over all of
  // them: synthetic seeds 1, 2, 3 and 1000 (120 frames, the bonnet in view), whose first 10
  // pairs give 53-69 % of the truth, are within 0.1-12 % of it with 40 (README).
  std::size_t max_pairs = 40;
  FocalEstimationOptions focal;
  void validate() const;  // throws InputError naming the option
};

struct CameraEstimate {
  std::string line;  // what was found, for the user
  // The pairs barely tell focal lengths apart or the estimate is at an end of the range: the
  // line says so and the caller should show it as a warning.
  bool poorly_determined = false;
  // The frames matched (sequence.frames[0], [1], ...), prepared under the mask given, which a
  // run with that mask reuses (run_odometry's SequenceStart::prepared).
  std::vector<PreparedFeatures> prepared;
};

// Sets sequence.camera's fx = fy and principal point to the estimate (no distortion) and
// camera_from to estimated. Features are found where `mask` is non-zero (empty: everywhere):
// the run's mask, so that the vehicle's own body, which stays put in every frame, does not pull
// the estimate towards no rotation. Throws InputError naming the sequence when no pair can be
// used ("no focal length from any source").
CameraEstimate estimate_camera(io::Sequence& sequence, const Matcher& matcher,
                               const CameraEstimationOptions& options = {},
                               const cv::Mat& mask = {});

}  // namespace matchloc
