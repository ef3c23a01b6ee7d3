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

cv::Mat build_mask(const io::Sequence& sequence, const cv::Size& size, const MaskOptions& options,
                   double& static_fraction) {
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

void OdometryOptions::validate() const {
  two_view.validate();
  heuristics.validate();
  scale.validate();
  if (mount) mount->validate("--camera-height");
  if (!(gap_threshold_s > 0)) throw InputError("--gap", "the gap threshold must be positive");
  if (window_frames < 2) throw InputError("--window", "the window holds at least 2 frames");
}

OdometryResult run_odometry(const io::Sequence& sequence, const Matcher& matcher,
                            const OdometryOptions& options,
                            const std::vector<const PairStage*>& stages) {
  options.validate();
  if (sequence.frames.size() < 2) {
    throw InputError(sequence.source, "a sequence needs at least two frames, it has " +
                                          std::to_string(sequence.frames.size()));
  }
  const HeuristicStage heuristics(options.heuristics);
  OdometryResult result;
  const ScaleSource source = options.heuristics.scale_source;
  const bool scaled = source == ScaleSource::ground || source == ScaleSource::automatic;
  const std::optional<CameraMount> mount = options.mount ? options.mount : sequence.camera.mount;
  std::optional<ScaleStage> scale;
  if (scaled && mount) {
    scale.emplace(source, *mount, options.scale);
  } else if (source == ScaleSource::ground) {
    throw InputError(sequence.source,
                     "the ground scale source needs the camera's height: give --camera-height or "
                     "a \"mount\" in camera.json");
  } else if (scaled) {
    result.warnings.push_back(sequence.source +
                              ": no camera height known (--camera-height), so the automatic "
                              "scale falls back to the speed or the constant");
  }

  result.trajectory.id = sequence.id;
  std::size_t next = 0;
  std::optional<DecodedFrame> first = decode_next(sequence, next, {}, result);
  if (!first) throw InputError(sequence.source, "no frame could be decoded");
  const cv::Size size = first->gray.size();
  if (sequence.camera.width > 0 &&
      (sequence.camera.width != size.width || sequence.camera.height != size.height)) {
    throw InputError(sequence.source,
                     "calibration is for " + std::to_string(sequence.camera.width) + "x" +
                         std::to_string(sequence.camera.height) + " images but the frames are " +
                         std::to_string(size.width) + "x" + std::to_string(size.height));
  }
  const cv::Mat mask = build_mask(sequence, size, options.mask, result.static_fraction);

  const bool solved_window = scale && source == ScaleSource::automatic;
  FrameWindow window(solved_window ? std::max(options.window_frames, options.scale.window_frames)
                                   : options.window_frames);
  const auto frame_of = [&](DecodedFrame&& decoded, std::shared_ptr<const FrameFeatures> f) {
    return WindowFrame{decoded.index, sequence.frames[decoded.index].timestamp,
                       std::move(decoded.gray), std::move(f)};
  };
  std::shared_ptr<const FrameFeatures> first_features = matcher.prepare(first->gray, mask);
  window.start(frame_of(std::move(*first), std::move(first_features)));
  result.frame_index.push_back(window.frames().back().index);
  const std::size_t total_pairs = sequence.frames.size() - 1;

  while (std::optional<DecodedFrame> current = decode_next(sequence, next, size, result)) {
    const WindowFrame& previous = window.frames().back();
    WindowPair pair;
    PairReport& report = pair.report;
    report.from = previous.index;
    report.to = current->index;
    report.dt = sequence.frames[report.to].timestamp - sequence.frames[report.from].timestamp;
    report.gap = report.dt > options.gap_threshold_s || report.to != report.from + 1;
    report.timings.decode_ms = current->decode_ms;

    auto start = Clock::now();
    std::shared_ptr<const FrameFeatures> features = matcher.prepare(current->gray, mask);
    report.timings.features_ms = ms_since(start);
    start = Clock::now();
    pair.matches = matcher.match(*previous.features, *features);
    report.timings.match_ms = ms_since(start);
    start = Clock::now();
    report.two_view = estimate_two_view(pair.matches, sequence.camera, options.two_view);
    report.timings.estimate_ms = ms_since(start);

    std::optional<PairReport> done =
        window.push(frame_of(std::move(*current), std::move(features)), std::move(pair));
    if (done) result.pairs.push_back(std::move(*done));
    if (options.on_pair_measured) {
      const auto& frames = window.frames();
      options.on_pair_measured(frames[frames.size() - 2], frames.back(), window.pairs().back());
    }
    start = Clock::now();
    heuristics.process(window, sequence.camera);
    if (scale) scale->process(window, sequence.camera);
    for (const PairStage* stage : stages) stage->process(window, sequence.camera);
    window.pairs().back().report.timings.stages_ms = ms_since(start);

    result.frame_index.push_back(window.frames().back().index);
    if (options.on_progress) options.on_progress(window.frames().back().index, total_pairs);
  }
  for (PairReport& report : window.drain()) result.pairs.push_back(std::move(report));
  if (solved_window && options.scale.whole_sequence && stages.empty())
    solve_sequence_scales(result.pairs, options.scale);
  if (result.pairs.empty())
    throw InputError(sequence.source, "fewer than two frames could be decoded");

  std::vector<Pose> next_from_prev;
  for (const PairReport& pair : result.pairs) next_from_prev.push_back(pair.pose.pose);
  result.trajectory.poses = compose_relative(next_from_prev);
  for (std::size_t i : result.frame_index) {
    result.trajectory.stamps.push_back(sequence.frames[i].timestamp);
    result.trajectory.names.push_back(sequence.frames[i].name);
  }
  return result;
}

}  // namespace matchloc
