// KITTI odometry: sequences/NN/{image_0,calib.txt,times.txt}, ground truth at poses/NN.txt.
#include <algorithm>
#include <cctype>
#include <cstdio>

#include "core/error.h"
#include "io/readers.h"
#include "io/text.h"
#include "io/trajectory_io.h"

namespace matchloc::io {
namespace {

// The sequence folder itself, or the only sequence under a root or its sequences/ folder.
fs::path kitti_sequence_dir(const fs::path& path) {
  if (is_kitti_sequence(path)) return path;
  const auto found =
      kitti_sequences_in(fs::is_directory(path / "sequences") ? path / "sequences" : path);
  if (found.size() == 1) return found.front();
  if (found.empty()) {
    throw InputError(path.string(),
                     "not a KITTI odometry sequence: no calib.txt and times.txt "
                     "here or in sequences/*/");
  }
  std::string names;
  for (const auto& dir : found) names += (names.empty() ? "" : ", ") + dir.filename().string();
  throw InputError(path.string(), "holds several KITTI sequences (" + names + "): pass one, e.g. " +
                                      found.front().string());
}

Camera read_kitti_calib(const fs::path& file) {
  for (const TextLine& line : read_content_lines(file.string())) {
    const auto fields = split_whitespace(line.text);
    if (fields.empty() || fields.front() != "P0:") continue;
    const std::string where = at_line(file.string(), line.number);
    if (fields.size() != 13) throw InputError(where, "P0 needs 12 numbers (a 3x4 matrix)");
    std::vector<double> P;
    for (std::size_t i = 1; i < fields.size(); ++i) {
      P.push_back(parse_number(fields[i], where, "P0 "));
    }
    Camera camera;
    camera.fx = P[0];
    camera.cx = P[2];
    camera.fy = P[5];
    camera.cy = P[6];
    return camera;
  }
  throw InputError(file.string(), "no P0 line (the left grayscale camera's projection matrix)");
}

std::vector<double> read_kitti_times(const fs::path& file) {
  std::vector<double> stamps;
  std::optional<double> previous;
  for (const TextLine& line : read_content_lines(file.string())) {
    const std::string name = "frame " + std::to_string(stamps.size());
    stamps.push_back(next_stamp(line.text, at_line(file.string(), line.number), name, previous));
  }
  if (stamps.empty()) throw InputError(file.string(), "holds no timestamps");
  return stamps;
}

std::string kitti_image_name(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu.png", index);
  return name;
}

// The highest frame index with an image (NNNNNN.png) in image_0.
std::size_t last_kitti_image(const fs::path& image_dir) {
  if (!fs::is_directory(image_dir)) throw InputError(image_dir.string(), "missing image folder");
  std::optional<std::size_t> last;
  for (const auto& entry : fs::directory_iterator(image_dir)) {
    const std::string stem = entry.path().stem().string();
    if (entry.path().extension() != ".png" || stem.size() != 6 ||
        !std::all_of(stem.begin(), stem.end(), [](unsigned char c) { return std::isdigit(c); })) {
      continue;
    }
    last = std::max(last.value_or(0), static_cast<std::size_t>(std::stoul(stem)));
  }
  if (!last) {
    throw InputError(image_dir.string(), "no images (expected 000000.png, 000001.png, ...)");
  }
  return *last;
}

}  // namespace

bool is_kitti_sequence(const fs::path& dir) {
  return fs::is_regular_file(dir / "calib.txt") && fs::is_regular_file(dir / "times.txt");
}

std::vector<fs::path> kitti_sequences_in(const fs::path& dir) {
  std::vector<fs::path> found;
  if (!fs::is_directory(dir)) return found;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (is_kitti_sequence(entry.path())) found.push_back(entry.path());
  }
  std::sort(found.begin(), found.end());
  return found;
}

Sequence read_kitti_format(const fs::path& path, const ReadOptions& options) {
  const fs::path dir = kitti_sequence_dir(path);
  const fs::path times_file = dir / "times.txt";
  const fs::path image_dir = dir / "image_0";
  const std::vector<double> stamps = read_kitti_times(times_file);
  const std::size_t last = last_kitti_image(image_dir);
  if (last >= stamps.size()) {
    throw InputError((image_dir / kitti_image_name(last)).string(),
                     "has no timestamp: " + times_file.string() + " has " +
                         std::to_string(stamps.size()) + " lines");
  }

  Sequence sequence = new_sequence(dir, dir.filename().string());
  for (std::size_t i = 0; i <= last; ++i) {
    sequence.frames.push_back(
        {stamps[i], (image_dir / kitti_image_name(i)).string(), kitti_image_name(i)});
  }
  const fs::path poses_file = dir.parent_path().parent_path() / "poses" / (sequence.id + ".txt");
  if (fs::exists(poses_file)) {
    std::vector<Pose> poses =
        read_trajectories(poses_file.string(), TrajectoryFormat::kitti).front().poses;
    if (poses.size() != stamps.size()) {
      throw InputError(poses_file.string(), "has " + std::to_string(poses.size()) +
                                                " poses but times.txt has " +
                                                std::to_string(stamps.size()) + " timestamps");
    }
    poses.resize(sequence.frames.size());
    sequence.ground_truth = std::move(poses);
  }
  keep_selected(sequence, options);
  const fs::path calib_file = dir / "calib.txt";
  sequence.camera = read_kitti_calib(calib_file);
  return finish_sequence(std::move(sequence), calib_file.string());
}

}  // namespace matchloc::io
