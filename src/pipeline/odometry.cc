#include "pipeline/odometry.h"

#include <chrono>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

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

struct DecodedFrame {
  std::size_t index;
  cv::Mat gray;
  double decode_ms;
};

// Decodes the next usable frame at or after `next`, warning about and skipping unreadable ones.
std::optional<DecodedFrame> decode_next(const io::Sequence& sequence, std::size_t& next,
                                        const cv::Size& expected,
                                        std::vector<std::string>& warnings) {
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
      warnings.push_back(std::string(e.what()) + " (frame skipped)");
    }
  }
  return std::nullopt;
}

}  // namespace

SequenceStart start_sequence(const io::Sequence& sequence, const cv::Size& size,
                             const MaskOptions& options) {
  SequenceStart start;
  start.mask = manual_mask(options, size);
  if (options.detect_static_regions) {
    const cv::Mat dynamic = detect_mask_from_samples(sequence, size);
    if (dynamic.empty()) return start;  // no sampled frame decoded; the loop reports them
    start.static_fraction = 1.0 - cv::countNonZero(dynamic) / static_cast<double>(size.area());
    start.mask &= dynamic;
  }
  return start;
}

cv::Mat manual_mask(const MaskOptions& options, const cv::Size& size) {
  cv::Mat mask(size, CV_8U, cv::Scalar(255));
  if (!options.mask_path.empty()) mask &= load_manual_mask(options.mask_path, size);
  if (options.crop) {
    const cv::Rect inside = *options.crop & cv::Rect(cv::Point(), size);
    if (inside.area() == 0) throw InputError("--crop", "the crop rectangle lies outside the image");
    cv::Mat cropped(size, CV_8U, cv::Scalar(0));
    cropped(inside).setTo(255);
    mask &= cropped;
  }
  return mask;
}

void OdometryOptions::validate() const {
  two_view.validate();
  heuristics.validate();
  scale.validate();
  bundle.validate();
  if (mount) mount->validate("--camera-height");
  if (!(gap_threshold_s > 0)) throw InputError("--gap", "the gap threshold must be positive");
  if (window_frames < 2) throw InputError("--window", "the window holds at least 2 frames");
}

namespace {

std::optional<ScaleStage> make_scale_stage(const OdometryOptions& options, const Camera& camera,
                                           const std::string& source, OdometryResult& result) {
  const ScaleSource scale_source = options.heuristics.scale_source;
  const bool scaled = scale_source == ScaleSource::ground || scale_source == ScaleSource::automatic;
  const std::optional<CameraMount> mount = options.mount ? options.mount : camera.mount;
  if (scaled && mount) return ScaleStage(scale_source, *mount, options.scale);
  if (scale_source == ScaleSource::ground) {
    throw InputError(source,
                     "the ground scale source needs the camera's height: give --camera-height or "
                     "a \"mount\" in camera.json");
  }
  if (scaled) {
    result.warnings.push_back(source +
                              ": no camera height known (--camera-height), so the automatic "
                              "scale falls back to the speed or the constant");
  }
  return std::nullopt;
}

// The heuristics see the turn in progress in the pairs before the new one.
std::size_t window_capacity(const OdometryOptions& options, bool solved_window,
                            const HeuristicStage& heuristics) {
  std::size_t frames = std::max(options.window_frames, heuristics.window_frames());
  if (solved_window) frames = std::max(frames, options.scale.window_frames);
  if (options.bundle.mode != BundleMode::off)
    frames = std::max(frames, options.bundle.window_frames);
  return frames;
}

// The camera with the run's mount over its own: the two-view estimate's planar seed and the
// stages see the same mount as the scale stage.
Camera with_run_mount(Camera camera, const std::optional<CameraMount>& mount) {
  if (mount) camera.mount = mount;
  return camera;
}

std::optional<BundleStage> make_bundle_stage(const BundleOptions& options) {
  if (options.mode == BundleMode::off) return std::nullopt;
  return BundleStage(options);
}

}  // namespace

OdometryStream::OdometryStream(const Camera& camera, const Matcher& matcher,
                               const OdometryOptions& options, std::vector<const PairStage*> stages,
                               cv::Mat mask, std::string source)
    : camera_(with_run_mount(camera, options.mount)),
      matcher_(matcher),
      options_((options.validate(), options)),  // validated before any member reads it
      stages_(std::move(stages)),
      mask_(std::move(mask)),
      source_(std::move(source)),
      heuristics_(options.heuristics),
      scale_(make_scale_stage(options, camera, source_, result_)),
      bundle_(make_bundle_stage(options.bundle)),
      solved_window_(scale_ && options.heuristics.scale_source == ScaleSource::automatic),
      window_(window_capacity(options, solved_window_, heuristics_)) {}

Pose OdometryStream::add(cv::Mat gray, double timestamp, std::size_t index, double decode_ms,
                         PreparedFeatures prepared) {
  if (finished_) throw std::logic_error("OdometryStream::add after finish");
  if (gray.empty() || gray.type() != CV_8UC1)
    throw InputError(source_, "a frame must be a non-empty 8-bit grayscale image");
  if (!std::isfinite(timestamp))
    throw InputError(source_, "frame " + std::to_string(index) + " has no finite timestamp");
  const auto size_text = [](const cv::Size& s) {
    return std::to_string(s.width) + "x" + std::to_string(s.height);
  };
  if (window_.frames().empty()) {
    if (camera_.width > 0 && (camera_.width != gray.cols || camera_.height != gray.rows)) {
      throw InputError(source_, "calibration is for " + size_text({camera_.width, camera_.height}) +
                                    " images but the frames are " + size_text(gray.size()));
    }
    if (!mask_.empty() && mask_.size() != gray.size()) {
      throw InputError(source_, "the mask is " + size_text(mask_.size()) + " but the frames are " +
                                    size_text(gray.size()));
    }
    result_.trajectory.id = source_;
    window_.start({index, timestamp, gray,
                   prepared.features ? prepared.features : matcher_.prepare(gray, mask_)});
    stamps_.push_back(timestamp);
    result_.frame_index.push_back(index);
    return Pose::identity();
  }
  const WindowFrame& previous = window_.frames().back();
  if (gray.size() != previous.gray.size()) {
    throw InputError(source_, "frame " + std::to_string(index) + " is " + size_text(gray.size()) +
                                  ", the earlier frames are " + size_text(previous.gray.size()));
  }
  if (!(index > previous.index)) {
    throw InputError(source_, "frame " + std::to_string(index) + " does not come after frame " +
                                  std::to_string(previous.index));
  }
  WindowPair pair;
  PairReport& report = pair.report;
  report.from = previous.index;
  report.to = index;
  report.dt = timestamp - previous.timestamp;
  report.gap = report.dt > options_.gap_threshold_s || report.to != report.from + 1;
  report.timings.decode_ms = decode_ms;

  auto start = Clock::now();
  std::shared_ptr<const FrameFeatures> features = prepared.features;
  if (!features) features = matcher_.prepare(gray, mask_);
  report.timings.features_ms = prepared.features ? prepared.ms : ms_since(start);
  start = Clock::now();
  pair.matches = matcher_.match(*previous.features, *features);
  report.timings.match_ms = ms_since(start);
  start = Clock::now();
  report.two_view = estimate_two_view(pair.matches, camera_, options_.two_view,
                                      report.gap ? PairSpan::gap : PairSpan::interval);
  report.timings.estimate_ms = ms_since(start);

  if (options_.bundle.mode == BundleMode::full) sequence_matches_.push_back(pair.matches);
  std::optional<PairReport> done =
      window_.push({index, timestamp, std::move(gray), std::move(features)}, std::move(pair));
  if (done) result_.pairs.push_back(std::move(*done));
  if (options_.on_pair_measured) {
    const auto& frames = window_.frames();
    options_.on_pair_measured(frames[frames.size() - 2], frames.back(), window_.pairs().back());
  }
  start = Clock::now();
  heuristics_.process(window_, camera_);
  if (scale_) scale_->process(window_, camera_);
  for (const PairStage* stage : stages_) stage->process(window_, camera_);
  if (bundle_) bundle_->process(window_, camera_);
  window_.pairs().back().report.timings.stages_ms = ms_since(start);

  stamps_.push_back(timestamp);
  result_.frame_index.push_back(index);
  return poses().back();
}

std::vector<Pose> OdometryStream::relative_poses() const {
  std::vector<Pose> next_from_prev;
  for (const PairReport& pair : result_.pairs) next_from_prev.push_back(pair.pose.pose);
  for (const WindowPair& pair : window_.pairs()) next_from_prev.push_back(pair.report.pose.pose);
  // In the mount's reference frame (CameraMount::reference_from_camera): C (R, t) C^T.
  if (camera_.mount && !camera_.mount->reference_from_camera.isZero(0)) {
    const Pose C{rotation_from_vector(camera_.mount->reference_from_camera),
                 Eigen::Vector3d::Zero()};
    for (Pose& pose : next_from_prev) pose = C * pose * C.inverse();
  }
  return next_from_prev;
}

std::vector<Pose> OdometryStream::poses() const {
  if (stamps_.empty()) return {};
  return compose_relative(relative_poses());
}

OdometryResult OdometryStream::finish() {
  if (finished_) throw std::logic_error("OdometryStream::finish twice");
  finished_ = true;
  for (PairReport& report : window_.drain()) result_.pairs.push_back(std::move(report));
  if (solved_window_ && options_.scale.whole_sequence && stages_.empty())
    solve_sequence_scales(result_.pairs, options_.scale);
  if (options_.bundle.mode == BundleMode::full && result_.pairs.size() >= 2) {
    result_.sequence_bundle =
        adjust_sequence(result_.pairs, sequence_matches_, camera_, options_.bundle);
    sequence_matches_.clear();
  }
  if (result_.pairs.empty()) throw InputError(source_, "fewer than two frames could be decoded");
  result_.trajectory.poses = compose_relative(relative_poses());
  result_.trajectory.stamps = stamps_;
  return std::move(result_);
}

OdometryResult run_odometry(const io::Sequence& sequence, const Matcher& matcher,
                            const OdometryOptions& options,
                            const std::vector<const PairStage*>& stages,
                            std::optional<SequenceStart> start) {
  options.validate();
  if (sequence.frames.size() < 2) {
    throw InputError(sequence.source, "a sequence needs at least two frames, it has " +
                                          std::to_string(sequence.frames.size()));
  }
  std::vector<std::string> warnings;
  std::size_t next = 0;
  std::optional<DecodedFrame> first = decode_next(sequence, next, {}, warnings);
  if (!first) throw InputError(sequence.source, "no frame could be decoded");
  const cv::Size size = first->gray.size();
  if (!start) start = start_sequence(sequence, size, options.mask);
  OdometryStream stream(sequence.camera, matcher, options, stages, start->mask, sequence.source);
  const std::size_t total_pairs = sequence.frames.size() - 1;
  for (std::optional<DecodedFrame> frame = std::move(first); frame;
       frame = decode_next(sequence, next, size, warnings)) {
    // Handed over, not kept: the window releases a frame's features once it leaves.
    PreparedFeatures prepared;
    if (frame->index < start->prepared.size()) prepared = std::move(start->prepared[frame->index]);
    stream.add(std::move(frame->gray), sequence.frames[frame->index].timestamp, frame->index,
               frame->decode_ms, std::move(prepared));
    if (stream.frames() > 1 && options.on_progress) options.on_progress(frame->index, total_pairs);
  }
  OdometryResult result = stream.finish();
  result.trajectory.id = sequence.id;
  result.static_fraction = start->static_fraction;
  result.warnings.insert(result.warnings.end(), warnings.begin(), warnings.end());
  for (std::size_t i : result.frame_index)
    result.trajectory.names.push_back(sequence.frames[i].name);
  return result;
}

}  // namespace matchloc
