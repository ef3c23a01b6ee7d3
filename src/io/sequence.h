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

struct ReadOptions {
  InputFormat format = InputFormat::automatic;
  int every = 1;  // keep frames phase, phase + every, phase + 2 every, ...
  int phase = 0;
};

// Reads every sequence at `path` (the challenge CSV can hold several). Throws InputError naming
// the file and the problem for missing files, bad calibration, unsorted or duplicate timestamps,
// NaN in poses, frames without timestamps or an empty input. Image files are checked for
// existence here and decoded later by the pipeline.
std::vector<Sequence> read_sequences(const std::string& path, const ReadOptions& options);

// Frames k with k % every == phase; throws InputError when every < 1 or phase is out of range.
std::vector<std::size_t> subsample_indices(std::size_t count, int every, int phase);

// camera.json: fx, fy, cx, cy (or the challenge's Cx, Cy), optional k1 k2 p1 p2 k3, optional
// width/height.
Camera read_camera_json(const std::string& path);
void write_camera_json(const std::string& path, const Camera& camera);

// Writes the generic folder format (images must already be under dir/images/): frames.csv,
// camera.json and, when given, groundtruth.txt in TUM format.
void write_folder_metadata(const std::string& dir, const Sequence& sequence);

}  // namespace matchloc::io
