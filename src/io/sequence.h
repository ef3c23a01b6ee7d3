// io: readers and writers for the formats users already have (generic folder, KITTI odometry,
// TUM RGB-D, the AISG-SLA challenge CSV), camera.json, images.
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

// One camera's frames in time order, with ground truth world_from_camera when the source has it.
struct Sequence {
  std::string id;      // trajectory id (challenge CSV) or the folder name
  std::string source;  // the path it was read from, for messages
  Camera camera;
  std::vector<Frame> frames;
  std::optional<std::vector<Pose>> ground_truth;  // one per frame, world_from_camera
};

enum class InputFormat { automatic, folder, kitti, tum, aisg };
InputFormat parse_input_format(const std::string& name);  // throws InputError
std::string to_string(InputFormat format);

// What `automatic` resolves to: a .csv file -> aisg; a folder with rgb.txt -> tum; with calib.txt
// and times.txt, or with sequences/ -> kitti; with frames.csv -> folder. Throws InputError for a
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
std::vector<Sequence> read_sequences(const std::string& path, const ReadOptions& options);

// Frames k with k % every == phase; throws InputError when every < 1 or phase is out of range.
std::vector<std::size_t> subsample_indices(std::size_t count, int every, int phase);

// camera.json: fx, fy, cx, cy (or the challenge's Cx, Cy), optional k1 k2 p1 p2 k3, optional
// width/height. Throws InputError for a missing or malformed file and for invalid values.
Camera read_camera_json(const std::string& path);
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
