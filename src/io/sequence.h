// io: readers and writers for the formats users already have (generic folder, KITTI odometry,
// TUM RGB-D, the AISG-SLA challenge CSV, a plain folder of images, a video file), camera.json,
// images.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"

namespace matchloc::io {

struct Frame {
  double timestamp = 0;    // seconds, strictly increasing within a sequence
  std::string image_path;  // absolute or relative to the working directory
  std::string name;        // as the source names it (file name), written back in outputs
};

// Where a sequence's timestamps came from. listed: the format's own list (frames.csv, times.txt,
// rgb.txt, the challenge CSV); fps: frame k at k / --fps; file_names: the numbers in the image
// file names; exif: EXIF DateTimeOriginal + SubSecTimeOriginal; container: the video's
// presentation times; arrival: the seconds since the first frame arrived (live mode).
enum class StampSource { listed, fps, file_names, exif, container, arrival };
std::string to_string(StampSource source);
StampSource parse_stamp_source(const std::string& name);  // throws InputError

// Where a sequence's intrinsics came from. file: camera.json (or the format's calibration);
// flag: --camera; exif: the EXIF 35 mm equivalent focal length (a guess: no principal point,
// no distortion); estimated: from the essential matrices of the first pairs
// (pose/focal_estimation.h); unknown: none yet, fx and fy are 0 (only with
// ReadOptions::allow_unknown_focal).
enum class CameraSource { file, flag, exif, estimated, unknown };
std::string to_string(CameraSource source);
CameraSource parse_camera_source(const std::string& name);  // throws InputError

// One camera's frames in time order, with ground truth world_from_camera when the source has it.
struct Sequence {
  std::string id;      // trajectory id (challenge CSV) or the folder name
  std::string source;  // the path it was read from, for messages
  Camera camera;
  std::vector<Frame> frames;
  std::optional<std::vector<Pose>> ground_truth;  // one per frame, world_from_camera
  StampSource stamps_from = StampSource::listed;
  CameraSource camera_from = CameraSource::file;
  std::vector<std::string> warnings;  // the reader's (e.g. a focal length from EXIF), to print
};

// images: a plain folder of images without frames.csv; video: a video file (OpenCV's FFmpeg).
enum class InputFormat { automatic, folder, kitti, tum, aisg, images, video };
InputFormat parse_input_format(const std::string& name);  // throws InputError
std::string to_string(InputFormat format);

// What `automatic` resolves to: a .csv file -> aisg; a file with a video extension (.mp4, .avi,
// .mov, .mkv, .webm, .m4v, .mpg, .mpeg, .wmv, .flv, .ts, .mts) -> video; a folder with rgb.txt
// -> tum; with calib.txt and times.txt, or with sequences/ -> kitti; with frames.csv -> folder;
// holding .png/.jpg/.jpeg images (directly or under images/) -> images. Throws InputError for a
// missing path, an empty folder, or when nothing matches (the message lists what was looked for).
InputFormat detect_input_format(const std::string& path);

// Frames [first, end) of a sequence, as `--frames A:B` gives them (either end may be left out).
struct FrameRange {
  std::size_t first = 0;
  std::optional<std::size_t> end;  // none: to the last frame
};
// "A:B", "A:", ":B"; throws InputError naming `where` for anything else or for B <= A.
FrameRange parse_frame_range(const std::string& text, const std::string& where = "--frames");
std::string to_string(const FrameRange& range);

struct ReadOptions {
  InputFormat format = InputFormat::automatic;
  int every = 1;  // keep frames phase, phase + every, phase + 2 every, ...
  int phase = 0;
  FrameRange frames;  // applied first; every and phase count from its first frame
  // --fps: images and video only (the other formats list their timestamps). A folder of images:
  // frame k at k / fps. A video: the frame nearest each 1 / fps step; none: every frame.
  std::optional<double> fps;
  // --camera: replaces any calibration the input has (its width and height are the images').
  std::optional<Camera> camera;
  // Where a video's sampled frames are decoded to, one folder per video and rate (see
  // read_sequences); empty: $TMPDIR/matchloc-video.
  std::string video_cache_dir;
  // When no source gives a focal length, a sequence with CameraSource::unknown instead of an
  // InputError: for callers that estimate it (pipeline/camera_estimation.h).
  bool allow_unknown_focal = false;
  // Throws InputError naming --fps or --camera when out of range.
  void validate() const;
};

// Reads every sequence at `path` (the challenge CSV can hold several), keeping the frames that
// `every`/`phase` select, and their ground truth alike. Throws InputError naming the file and the
// problem for missing files, bad calibration, unsorted or duplicate timestamps, NaN in poses,
// frames without timestamps or an empty input. Every kept frame's image must exist (frames that
// `every` skips need not); the first kept image is decoded to fill the camera's width and height
// (an error when camera.json states another size); the rest are decoded later by the pipeline.
//
// Layouts and ground-truth rules:
// - folder: images/, frames.csv (`filename,timestamp`), camera.json or intrinsic_parameters.json,
//   optional groundtruth.txt (TUM) holding a pose within 1e-6 s of every kept frame.
// - kitti: `sequences/NN` (or a root or `sequences/` folder holding exactly one sequence) with
//   image_0/NNNNNN.png, calib.txt (P0), times.txt; optional ground truth ../../poses/NN.txt with
//   one line per line of times.txt. The sequence ends at the last image present in image_0 (a
//   partial download keeps the full times.txt); a kept frame before it without an image is an
//   error, and an image beyond the end of times.txt too.
// - tum: rgb.txt, camera.json beside it, optional groundtruth.txt: a frame between two poses at
//   most 0.1 s apart takes their interpolation (linear, slerp), otherwise the nearest pose within
//   0.1 s; a kept frame with neither is an error (delete groundtruth.txt to run without it).
// - aisg: `Filename,TrajectoryId,Timestamp[,Easting,Northing,Height,Roll,Pitch,Yaw]`, one
//   sequence per TrajectoryId in order of appearance, ground truth when the pose columns are
//   there; images at <dir>/<Filename>, <dir>/images/<Filename> or <dir>/<TrajectoryId>/<Filename>
//   (the first that exists), camera.json or intrinsic_parameters.json beside the CSV.
// - images: the .png/.jpg/.jpeg files of the folder (or, when it has none, of its images/),
//   sorted by name in natural order (digit runs compare as numbers: frame_2 before frame_10).
//   Timestamps, the first source that gives all of them strictly increasing: --fps; the numbers
//   in the file names (stamp_from_file_name); EXIF DateTimeOriginal + SubSecTimeOriginal (JPEG).
//   Camera: --camera, camera.json or intrinsic_parameters.json in the folder, the EXIF 35 mm
//   equivalent focal length of the first kept image (with a warning), else unknown. No ground
//   truth (evaluate against a file with `matchloc eval`).
// - video: frames sampled at --fps (the frame nearest each step from the first frame on) or
//   every frame, timestamps the container's presentation times (CAP_PROP_POS_MSEC). The
//   pipeline reads frames from image files, so the sampled frames are decoded once into
//   video_cache_dir/<key>/ as PNG (lossless: the same pixels as decoding in memory), where the
//   key hashes the video's absolute path, size, modification time and --fps: an unchanged call
//   reuses them, a changed video gets a new folder. Camera: --camera, else unknown.
// Every reader applies --camera where given; --fps for another format is an InputError.
std::vector<Sequence> read_sequences(const std::string& path, const ReadOptions& options);

// Frames k with k % every == phase; throws InputError when every < 1 or phase is out of range.
std::vector<std::size_t> subsample_indices(std::size_t count, int every, int phase);

// --camera "fx,fy,cx,cy[,k1,k2,p1,p2,k3]" (pixels; distortion as OpenCV's), or the path of a
// camera.json (ending in .json: its intrinsics and mount, as read_camera_json reads them);
// throws InputError naming --camera for another count, a non-number or invalid values.
Camera parse_camera_flag(const std::string& text);
std::string to_string(const Camera& camera);  // the same form, all nine values

// Natural order of file names: runs of digits compare by value (then by length, so that "01"
// and "1" differ), the rest byte by byte.
bool natural_less(const std::string& a, const std::string& b);

// The timestamp in seconds a file name gives: the last number in its stem (without the
// extension), digits with an optional fractional part, e.g. "000123.png" -> 123, "frame_12.5.jpg"
// -> 12.5, "1341847980.722988.png" -> 1341847980.722988. An integer part of 10 to 19 digits is
// a Unix time: 10-12 digits seconds, 13-15 milliseconds, 16-18 microseconds, 19 nanoseconds
// (converted to seconds). None when the stem holds no digit.
std::optional<double> stamp_from_file_name(const std::string& file_name);

// camera.json: fx, fy, cx, cy (or the challenge's Cx, Cy), optional k1 k2 p1 p2 k3, optional
// width/height and mount. Throws InputError for a missing or malformed file and for invalid values.
Camera read_camera_json(const std::string& path);
// The same from the file's text; errors name `source`.
Camera parse_camera_json(const std::string& text, const std::string& source);
// camera.json's text for `camera` (what write_camera_json writes).
std::string camera_json_text(const Camera& camera);
void write_camera_json(const std::string& path, const Camera& camera);
// dir/camera.json, else dir/intrinsic_parameters.json; throws InputError naming both when neither
// exists.
std::string find_camera_file(const std::string& dir);

// Writes the generic folder format (images must already be under dir/images/, named by
// Frame::name): frames.csv, camera.json and, when the sequence has ground truth,
// groundtruth.txt in TUM format (removing a stale one otherwise), so that reading the folder
// gives the sequence back.
void write_folder_metadata(const std::string& dir, const Sequence& sequence);

}  // namespace matchloc::io
