// Matches the first pairs of a sequence without a focal length and estimates it.
#include "pipeline/camera_estimation.h"

#include <chrono>
#include <cstdio>

#include "core/error.h"
#include "io/image.h"

namespace matchloc {

void CameraEstimationOptions::validate() const {
  if (pairs < 1) throw InputError("camera_estimation.pairs", "must be at least 1");
  focal.validate();
}

CameraEstimate estimate_camera(io::Sequence& sequence, const Matcher& matcher,
                               const CameraEstimationOptions& options, const cv::Mat& mask) {
  options.validate();
  std::vector<std::vector<Match>> pairs;
  std::vector<PreparedFeatures> prepared;
  const std::size_t frames = std::min(sequence.frames.size(), options.pairs + 1);
  for (std::size_t k = 0; k < frames; ++k) {
    const cv::Mat gray = io::load_gray(sequence.frames[k].image_path);
    const auto start = std::chrono::steady_clock::now();
    PreparedFeatures current{matcher.prepare(gray, mask), 0};
    current.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!prepared.empty())
      pairs.push_back(matcher.match(*prepared.back().features, *current.features));
    prepared.push_back(std::move(current));
  }
  Camera& camera = sequence.camera;
  const std::optional<FocalEstimate> estimate =
      estimate_focal_length(pairs, camera.width, camera.height, options.focal);
  if (!estimate) {
    throw InputError(sequence.source,
                     "no focal length from any source: no camera.json, --camera or EXIF focal "
                     "length, and none of the first " +
                         std::to_string(pairs.size()) + " pairs has enough matches to estimate it");
  }
  camera.fx = camera.fy = estimate->focal_px;
  camera.cx = estimate->cx;
  camera.cy = estimate->cy;
  camera.dist = {};
  camera.validate(sequence.source);
  sequence.camera_from = io::CameraSource::estimated;

  char line[256];
  std::snprintf(line, sizeof line,
                "focal length estimated from %zu pairs: %.1f px (horizontal field of view %.1f "
                "deg), principal point (%.1f, %.1f)",
                estimate->pairs_used, estimate->focal_px, estimate->fov_deg, estimate->cx,
                estimate->cy);
  CameraEstimate result{line, false, std::move(prepared)};
  // Below this contrast the cost is nearly flat: straight driving without turns.
  constexpr double kWeakContrast = 1.05;
  if (estimate->at_bound || estimate->contrast < kWeakContrast) {
    result.poorly_determined = true;
    result.line += "; poorly determined (" +
                   std::string(estimate->at_bound ? "at the end of the range scanned"
                                                  : "the pairs barely tell focal lengths apart") +
                   "): give --camera for a calibrated one";
  }
  return result;
}

}  // namespace matchloc
