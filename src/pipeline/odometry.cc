#include "pipeline/odometry.h"

#include <chrono>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "io/image.h"
#include "pipeline/static_mask.h"

namespace matchloc {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

cv::Mat load_manual_mask(const std::string& path, const cv::Size& size) {
  cv::Mat mask = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (mask.empty()) throw InputError(path, "cannot read the mask image");
  if (mask.size() != size) {
    throw InputError(path, "mask is " + std::to_string(mask.cols) + "x" +
                               std::to_string(mask.rows) + " but the images are " +
                               std::to_string(size.width) + "x" + std::to_string(size.height));
  }
  return mask;
}

// Static-region detection looks at frames spread over the whole sequence, so that a slow start
// does not make the road look static.
cv::Mat detect_mask_from_samples(const io::Sequence& sequence, const cv::Size& size) {
  const StaticMaskOptions options;
  const std::size_t n = sequence.frames.size();
  const std::size_t samples = std::min<std::size_t>(n, options.max_samples);
  std::vector<cv::Mat> frames;
  for (std::size_t s = 0; s < samples; ++s) {
    const std::size_t i = samples == 1 ? 0 : s * (n - 1) / (samples - 1);
    try {
      cv::Mat gray = io::load_gray(sequence.frames[i].image_path);
      if (gray.size() == size) frames.push_back(std::move(gray));
    } catch (const InputError&) {
      // Unreadable frames are reported by the main loop.
    }
  }
  return detect_static_mask(frames, options);
}

cv::Mat build_mask(const io::Sequence& sequence, const cv::Size& size,
                   const OdometryOptions& options, double& static_fraction) {
  cv::Mat mask(size, CV_8U, cv::Scalar(255));
  if (!options.mask_path.empty()) mask &= load_manual_mask(options.mask_path, size);
  if (options.crop) {
    const cv::Rect inside = *options.crop & cv::Rect(cv::Point(), size);
    if (inside.area() == 0) throw InputError("--crop", "the crop rectangle lies outside the image");
    cv::Mat cropped(size, CV_8U, cv::Scalar(0));
    cropped(inside).setTo(255);
    mask &= cropped;
  }
  static_fraction = 0;
  if (options.detect_static_regions) {
    const cv::Mat dynamic = detect_mask_from_samples(sequence, size);
    if (dynamic.empty()) return mask;  // no sampled frame decoded; the loop reports them
    static_fraction = 1.0 - cv::countNonZero(dynamic) / static_cast<double>(size.area());
    mask &= dynamic;
  }
  return mask;
}

struct DecodedFrame {
  std::size_t index;
  cv::Mat gray;
  double decode_ms;
};

// Decodes the next usable frame at or after `next`, warning about and skipping unreadable ones.
std::optional<DecodedFrame> decode_next(const io::Sequence& sequence, std::size_t& next,
                                        const cv::Size& expected, OdometryResult& result) {
  for (; next < sequence.frames.size(); ++next) {
    const io::Frame& frame = sequence.frames[next];
    const auto start = Clock::now();
    try {
      cv::Mat gray = io::load_gray(frame.image_path);
      if (!expected.empty() && gray.size() != expected) {
        throw InputError(frame.image_path, "image is " + std::to_string(gray.cols) + "x" +
                                               std::to_string(gray.rows) + ", the sequence is " +
                                               std::to_string(expected.width) + "x" +
                                               std::to_string(expected.height));
      }
      return DecodedFrame{next++, std::move(gray), ms_since(start)};
    } catch (const InputError& e) {
      result.warnings.push_back(std::string(e.what()) + " (frame skipped)");
    }
  }
  return std::nullopt;
}

}  // namespace

OdometryResult run_odometry(const io::Sequence& sequence, const OdometryOptions& options) {
  if (sequence.frames.size() < 2) {
    throw InputError(sequence.source, "a sequence needs at least two frames, it has " +
                                          std::to_string(sequence.frames.size()));
  }
  const std::unique_ptr<Matcher> matcher = make_matcher(options.matcher, options.matcher_options);

  OdometryResult result;
  result.trajectory.id = sequence.id;
  std::size_t next = 0;
  std::optional<DecodedFrame> previous = decode_next(sequence, next, {}, result);
  if (!previous) throw InputError(sequence.source, "no frame could be decoded");
  const cv::Size size = previous->gray.size();
  if (sequence.camera.width > 0 &&
      (sequence.camera.width != size.width || sequence.camera.height != size.height)) {
    throw InputError(sequence.source,
                     "calibration is for " + std::to_string(sequence.camera.width) + "x" +
                         std::to_string(sequence.camera.height) + " images but the frames are " +
                         std::to_string(size.width) + "x" + std::to_string(size.height));
  }
  const cv::Mat mask = build_mask(sequence, size, options, result.static_fraction);

  auto start = Clock::now();
  std::shared_ptr<const FrameFeatures> previous_features = matcher->prepare(previous->gray, mask);
  std::vector<Pose> next_from_prev;
  result.frame_index.push_back(previous->index);
  const std::size_t total_pairs = sequence.frames.size() - 1;

  while (std::optional<DecodedFrame> current = decode_next(sequence, next, size, result)) {
    PairReport pair;
    pair.from = previous->index;
    pair.to = current->index;
    pair.dt = sequence.frames[pair.to].timestamp - sequence.frames[pair.from].timestamp;
    pair.gap = pair.dt > options.gap_threshold_s || pair.to != pair.from + 1;
    pair.decode_ms = current->decode_ms;

    start = Clock::now();
    std::shared_ptr<const FrameFeatures> features = matcher->prepare(current->gray, mask);
    pair.features_ms = ms_since(start);
    start = Clock::now();
    const std::vector<Match> matches = matcher->match(*previous_features, *features);
    pair.match_ms = ms_since(start);
    pair.geometry = estimate_two_view(matches, sequence.camera, pair.dt, options.pose);

    next_from_prev.push_back(pair.geometry.pose);
    result.frame_index.push_back(pair.to);
    result.pairs.push_back(pair);
    previous = std::move(current);
    previous_features = std::move(features);
    if (options.on_progress) options.on_progress(pair.to, total_pairs);
  }
  if (result.pairs.empty())
    throw InputError(sequence.source, "fewer than two frames could be decoded");

  result.trajectory.poses = compose_relative(next_from_prev);
  for (std::size_t i : result.frame_index) {
    result.trajectory.stamps.push_back(sequence.frames[i].timestamp);
    result.trajectory.names.push_back(sequence.frames[i].name);
  }
  return result;
}

}  // namespace matchloc
