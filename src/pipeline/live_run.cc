#include "pipeline/live_run.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <system_error>

#include "core/error.h"
#include "io/image.h"
#include "io/sequence.h"

namespace matchloc {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

// --camera, else camera.json beside the first frame or one folder up (a sequence folder's
// images/).
io::Sequence live_sequence(const RunRequest& request, const std::string& source,
                           const fs::path& first_frame) {
  io::Sequence sequence;
  sequence.source = source;
  sequence.id = fs::path(source).filename().string();
  if (request.read.camera) {
    sequence.camera = *request.read.camera;
    sequence.camera_from = io::CameraSource::flag;
    return sequence;
  }
  const fs::path folder = first_frame.parent_path();
  for (const fs::path& dir : {folder, folder.parent_path()}) {
    const fs::path file = dir / "camera.json";
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) {
      sequence.camera = io::read_camera_json(file.string());
      sequence.camera_from = io::CameraSource::file;
      return sequence;
    }
  }
  throw InputError(source,
                   "live mode needs the camera: give --camera fx,fy,cx,cy or put a "
                   "camera.json beside the frames");
}

// How the frames get their timestamps, decided at the first frame.
class Stamper {
 public:
  Stamper(const io::FedFrame& first, std::optional<double> fps) : fps_(fps), start_(first.seen) {
    if (first.timestamp)
      source_ = io::StampSource::listed;
    else if (io::stamp_from_file_name(fs::path(first.path).filename().string()))
      source_ = io::StampSource::file_names;
    else if (fps)
      source_ = io::StampSource::fps;
    else
      source_ = io::StampSource::arrival;
  }

  // None when the frame lacks what the first one had (then it is skipped).
  std::optional<double> stamp(const io::FedFrame& frame, std::size_t k) const {
    switch (source_) {
      case io::StampSource::listed:
        return frame.timestamp;
      case io::StampSource::file_names:
        return io::stamp_from_file_name(fs::path(frame.path).filename().string());
      case io::StampSource::fps:
        return static_cast<double>(k) / *fps_;
      default:
        return ms_between(start_, frame.seen) / 1000.0;
    }
  }
  io::StampSource source() const { return source_; }

 private:
  std::optional<double> fps_;
  Clock::time_point start_;
  io::StampSource source_ = io::StampSource::listed;
};

// The first call of a matcher (its thread pool, buffers, lazily loaded weights) and of the image
// decoders costs several times a later one's: paid here, while the first frame is awaited,
// rather than in its latency (KITTI 07 with sift: 362 ms, against 80-110 ms for the others;
// about 117 ms once warmed, 55 ms after a 720p warm-up, which though costs a sanitized build
// half a second before a queued first frame). Its own generator, so that nothing a batch run
// draws changes; written and read through a file, as the program opens OpenCV's codecs only for
// imread and imwrite (cli/lazy_imgcodecs.cc).
void warm_up(const Matcher& matcher) {
  cv::Mat noise(480, 640, CV_8U);
  cv::RNG(1).fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(5, 5), 1.5);  // texture that gives features
  for (const char* format : {".png", ".jpg"}) {
    const fs::path file =
        fs::temp_directory_path() / ("matchloc-warm-up-" + std::to_string(::getpid()) + format);
    try {
      io::write_image(file.string(), noise);
      io::load_gray(file.string());
    } catch (const InputError&) {  // no temporary folder to write in: the first frame pays
    }
    std::error_code ignored;
    fs::remove(file, ignored);
  }
  const auto features = matcher.prepare(noise, cv::Mat());
  matcher.match(*features, *features);
}

}  // namespace

RunSummary run_live(const RunRequest& request, io::FrameFeed& feed,
                    const std::function<void(const LivePose&)>& on_pose,
                    const std::atomic<bool>& stop) {
  RunRequest live = request;
  live.input = feed.source();
  live.odometry.mask.detect_static_regions = false;  // recorded so, for a batch rerun to agree
  create_out_dir(live.out_dir);  // before the first frame, so that a wrong path fails at once
  const std::unique_ptr<Matcher> matcher = make_matcher(live.matcher, live.matcher_options);
  warm_up(*matcher);

  std::optional<io::FedFrame> fed = feed.next(stop);
  if (!fed) throw InputError(feed.source(), "no frame arrived");
  io::Sequence sequence = live_sequence(live, feed.source(), fed->path);
  const Stamper stamper(*fed, live.read.fps);
  sequence.stamps_from = stamper.source();
  if (request.odometry.mask.detect_static_regions && request.on_input_note) {
    request.on_input_note(feed.source() +
                          ": no static-region detection live (it needs frames from the whole "
                          "sequence); --mask or --crop hide the vehicle");
  }
  std::optional<OdometryStream> stream;
  std::vector<std::string> warnings;
  for (std::size_t k = 0; fed; ++k, fed = feed.next(stop)) {
    const std::string name = fs::path(fed->path).filename().string();
    const std::optional<double> stamp = stamper.stamp(*fed, k);
    if (!stamp || (!sequence.frames.empty() && !(*stamp > sequence.frames.back().timestamp))) {
      warnings.push_back(fed->path +
                         ": its timestamp does not come after the previous frame's "
                         "(frame skipped)");
      continue;
    }
    cv::Mat gray;
    const auto decode_start = Clock::now();
    try {
      gray = io::load_gray(fed->path);
    } catch (const InputError& e) {
      warnings.push_back(std::string(e.what()) + " (frame skipped)");
      continue;
    }
    if (!stream) {
      live.odometry.on_pair_measured = match_drawer(live, sequence, false);
      stream.emplace(sequence.camera, *matcher, live.odometry, std::vector<const PairStage*>{},
                     manual_mask(live.odometry.mask, gray.size()), sequence.source);
    }
    const std::size_t index = sequence.frames.size();
    sequence.frames.push_back({*stamp, fed->path, name});
    const Pose pose =
        stream->add(std::move(gray), *stamp, index, ms_between(decode_start, Clock::now()));
    on_pose({index, name, *stamp, pose, ms_between(fed->seen, Clock::now())});
  }
  if (!stream) throw InputError(feed.source(), "no frame could be read");
  OdometryResult result = stream->finish();
  result.trajectory.id = sequence.id;
  for (const io::Frame& frame : sequence.frames) result.trajectory.names.push_back(frame.name);
  result.warnings.insert(result.warnings.end(), warnings.begin(), warnings.end());
  return write_run_folder(live, {sequence}, {std::move(result)}, matcher->weights_file());
}

}  // namespace matchloc
