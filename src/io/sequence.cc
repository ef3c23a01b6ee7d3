// Dispatch and detection of the input formats, subsampling, and the steps all readers share.
#include "io/sequence.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <system_error>

#include "core/error.h"
#include "io/image.h"
#include "io/readers.h"
#include "io/text.h"

namespace matchloc::io {

// --- steps the readers share (readers.h) ----------------------------------------------------

double next_stamp(std::string_view text, const std::string& where, const std::string& name,
                  std::optional<double>& previous) {
  if (text.empty()) throw InputError(where, "frame '" + name + "' has no timestamp");
  const double stamp = parse_number(text, where, "timestamp ");
  if (previous && stamp == *previous) {
    throw InputError(where, "duplicate timestamp " + format_number(stamp));
  }
  if (previous && stamp < *previous) {
    throw InputError(where, "timestamp " + format_number(stamp) + " is before the previous one (" +
                                format_number(*previous) + "): frames must be sorted by time");
  }
  previous = stamp;
  return stamp;
}

void require_file(const fs::path& file, const std::string& purpose) {
  if (!fs::is_regular_file(file)) throw InputError(file.string(), "missing (" + purpose + ")");
}

Sequence new_sequence(const fs::path& source, const std::string& id) {
  Sequence sequence;
  sequence.id = id;
  sequence.source = source.string();
  return sequence;
}

void keep_selected(Sequence& sequence, const ReadOptions& options) {
  if (sequence.frames.empty()) throw InputError(sequence.source, "lists no frames");
  const std::size_t count = sequence.frames.size();
  const std::size_t first = std::min(options.frames.first, count);
  const std::size_t end = std::clamp(options.frames.end.value_or(count), first, count);
  std::vector<std::size_t> kept = subsample_indices(end - first, options.every, options.phase);
  for (std::size_t& k : kept) k += first;
  if (end - first < count && kept.size() < 2) {
    throw InputError(sequence.source, "--frames " + to_string(options.frames) + " keeps " +
                                          std::to_string(kept.size()) + " of its " +
                                          std::to_string(count) + " frames");
  }
  if (kept.empty()) {
    throw InputError(sequence.source, "--every " + std::to_string(options.every) + " --phase " +
                                          std::to_string(options.phase) + " keeps none of its " +
                                          std::to_string(sequence.frames.size()) + " frames");
  }
  std::vector<Frame> frames;
  std::vector<Pose> poses;
  for (std::size_t k : kept) {
    frames.push_back(sequence.frames[k]);
    if (sequence.ground_truth) poses.push_back((*sequence.ground_truth)[k]);
  }
  sequence.frames = std::move(frames);
  if (sequence.ground_truth) sequence.ground_truth = std::move(poses);
}

Sequence finish_sequence(Sequence sequence, const std::string& camera_file) {
  for (const Frame& frame : sequence.frames) {
    std::error_code error;  // a name too long for the file system is a missing image too
    if (!fs::is_regular_file(frame.image_path, error)) {
      throw InputError(frame.image_path,
                       "image of frame '" + frame.name + "' of " + sequence.source + " is missing");
    }
  }
  const cv::Size size = load_gray(sequence.frames.front().image_path).size();
  Camera& camera = sequence.camera;
  if (camera.width > 0 && (camera.width != size.width || camera.height != size.height)) {
    throw InputError(camera_file, "gives the image size " + std::to_string(camera.width) + "x" +
                                      std::to_string(camera.height) + " but " +
                                      sequence.frames.front().image_path + " is " +
                                      std::to_string(size.width) + "x" +
                                      std::to_string(size.height));
  }
  camera.width = size.width;
  camera.height = size.height;
  if (sequence.camera_from == CameraSource::unknown) {
    camera.cx = (size.width - 1) / 2.0;  // pixel centres at integers, as OpenCV's
    camera.cy = (size.height - 1) / 2.0;
    return sequence;
  }
  camera.validate(camera_file);
  return sequence;
}

// --- sequence.h ------------------------------------------------------------------------------

namespace {

// The name of each value of an enum whose values run 0, 1, ... in `names`' order, and back.
template <typename Enum, std::size_t N>
Enum parse_enum(const std::string& name, const char* const (&names)[N], const std::string& where,
                const std::string& what) {
  std::string expected;
  for (std::size_t i = 0; i < N; ++i) {
    if (name == names[i]) return static_cast<Enum>(i);
    expected += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + names[i];
  }
  throw InputError(where, "unknown " + what + " '" + name + "' (expected " + expected + ")");
}

constexpr const char* kFormatNames[] = {"auto", "folder", "kitti", "tum",
                                        "aisg", "images", "video"};
constexpr const char* kStampSourceNames[] = {"listed", "fps", "file_names", "exif", "container",
                                               "arrival"};
constexpr const char* kCameraSourceNames[] = {"file", "flag", "exif", "estimated", "unknown"};

bool is_video_file(const fs::path& path) {
  static const char* const kExtensions[] = {".mp4", ".avi",  ".mov", ".mkv", ".webm", ".m4v",
                                            ".mpg", ".mpeg", ".wmv", ".flv", ".ts",   ".mts"};
  const std::string ext = lower(path.extension().string());
  return std::find(std::begin(kExtensions), std::end(kExtensions), ext) != std::end(kExtensions);
}

}  // namespace

InputFormat parse_input_format(const std::string& name) {
  return parse_enum<InputFormat>(name, kFormatNames, "--format", "input format");
}

std::string to_string(InputFormat format) { return kFormatNames[static_cast<int>(format)]; }

StampSource parse_stamp_source(const std::string& name) {
  return parse_enum<StampSource>(name, kStampSourceNames, "timestamps_from", "timestamp source");
}

std::string to_string(StampSource source) { return kStampSourceNames[static_cast<int>(source)]; }

CameraSource parse_camera_source(const std::string& name) {
  return parse_enum<CameraSource>(name, kCameraSourceNames, "camera_from", "camera source");
}

std::string to_string(CameraSource source) { return kCameraSourceNames[static_cast<int>(source)]; }

void ReadOptions::validate() const {
  if (fps && !(*fps > 0 && std::isfinite(*fps))) {
    throw InputError("--fps",
                     "must be a positive number of frames per second, got " + format_number(*fps));
  }
  if (camera) camera->validate("--camera");
}

InputFormat detect_input_format(const std::string& path) {
  const fs::path input(path);
  if (!fs::exists(input)) throw InputError(path, "does not exist");
  if (!fs::is_directory(input)) {
    if (lower(input.extension().string()) == ".csv") return InputFormat::aisg;
    if (is_video_file(input)) return InputFormat::video;
    throw InputError(path,
                     "cannot tell the input format: a file must be a challenge .csv or a video "
                     "(.mp4, .avi, .mov, .mkv, ...); for the other formats pass the folder");
  }
  if (fs::is_empty(input)) throw InputError(path, "folder is empty");
  if (fs::exists(input / "rgb.txt")) return InputFormat::tum;
  if (is_kitti_sequence(input) || fs::is_directory(input / "sequences") ||
      !kitti_sequences_in(input).empty()) {
    return InputFormat::kitti;
  }
  if (fs::exists(input / "frames.csv")) return InputFormat::folder;
  if (holds_images(input)) return InputFormat::images;
  throw InputError(path,
                   "cannot tell the input format: looked for rgb.txt (tum), calib.txt + "
                   "times.txt or sequences/ (kitti), frames.csv (folder), .png/.jpg/.jpeg "
                   "images (images), a .csv file (aisg) or a video file; pass --format to choose");
}

namespace {

std::vector<Sequence> read_format(const std::string& path, InputFormat format,
                                  const ReadOptions& options) {
  switch (format) {
    case InputFormat::folder:
      return {read_folder_format(path, options)};
    case InputFormat::kitti:
      return {read_kitti_format(path, options)};
    case InputFormat::tum:
      return {read_tum_format(path, options)};
    case InputFormat::aisg:
      return read_aisg_format(path, options);
    case InputFormat::images:
      return {read_image_folder(path, options)};
    case InputFormat::video:
      return {read_video(path, options)};
    case InputFormat::automatic:
      break;
  }
  throw std::logic_error("read_sequences: unhandled input format");
}

}  // namespace

std::vector<Sequence> read_sequences(const std::string& path, const ReadOptions& options) {
  options.validate();
  const InputFormat format =
      options.format == InputFormat::automatic ? detect_input_format(path) : options.format;
  const bool own_sources = format == InputFormat::images || format == InputFormat::video;
  if (options.fps && !own_sources) {
    throw InputError("--fps", "applies to a folder of images or a video; " + path + " (" +
                                  to_string(format) + ") lists its own timestamps");
  }
  std::vector<Sequence> sequences = read_format(path, format, options);
  for (Sequence& sequence : sequences) {
    if (options.camera && !own_sources) {  // those two apply it themselves
      Camera camera = *options.camera;
      camera.width = sequence.camera.width;
      camera.height = sequence.camera.height;
      camera.validate("--camera");
      sequence.camera = camera;
      sequence.camera_from = CameraSource::flag;
    }
    if (sequence.camera_from == CameraSource::unknown && !options.allow_unknown_focal) {
      throw InputError(sequence.source,
                       "no focal length: no camera.json, no --camera fx,fy,cx,cy and no EXIF "
                       "FocalLengthIn35mmFilm (`matchloc run` estimates it from the first pairs)");
    }
  }
  return sequences;
}

FrameRange parse_frame_range(const std::string& text, const std::string& where) {
  const std::size_t colon = text.find(':');
  const auto bad = [&](const std::string& why) {
    return InputError(where, "'" + text + "' is not a frame range A:B (" + why + ")");
  };
  if (colon == std::string::npos) throw bad("no colon");
  const auto number = [&](const std::string& part) -> std::optional<std::size_t> {
    if (part.empty()) return std::nullopt;
    if (part.find_first_not_of("0123456789") != std::string::npos) throw bad("not a frame number");
    return static_cast<std::size_t>(std::stoull(part));
  };
  FrameRange range;
  range.first = number(text.substr(0, colon)).value_or(0);
  range.end = number(text.substr(colon + 1));
  if (range.end && *range.end <= range.first) throw bad("B must be above A");
  return range;
}

std::string to_string(const FrameRange& range) {
  return std::to_string(range.first) + ":" + (range.end ? std::to_string(*range.end) : "");
}

std::vector<std::size_t> subsample_indices(std::size_t count, int every, int phase) {
  if (every < 1) throw InputError("--every", "must be at least 1, got " + std::to_string(every));
  if (phase < 0 || phase >= every) {
    throw InputError("--phase", "must lie in 0.." + std::to_string(every - 1) + " for --every " +
                                    std::to_string(every) + ", got " + std::to_string(phase));
  }
  std::vector<std::size_t> kept;
  for (auto k = static_cast<std::size_t>(phase); k < count; k += static_cast<std::size_t>(every)) {
    kept.push_back(k);
  }
  return kept;
}

}  // namespace matchloc::io
