// The generic folder: images/, frames.csv, camera.json, optional groundtruth.txt (TUM).
#include <algorithm>
#include <fstream>

#include "core/error.h"
#include "io/readers.h"
#include "io/text.h"
#include "io/trajectory_io.h"

namespace matchloc::io {
namespace {

constexpr double kFolderStampTolerance = 1e-6;  // s, frames.csv against groundtruth.txt

// The pose at each frame's timestamp, within kFolderStampTolerance.
std::vector<Pose> poses_at_stamps(const Trajectory& truth, const std::vector<Frame>& frames,
                                  const fs::path& file) {
  std::vector<Pose> poses;
  for (const Frame& frame : frames) {
    const auto it = std::lower_bound(truth.stamps.begin(), truth.stamps.end(),
                                     frame.timestamp - kFolderStampTolerance);
    if (it == truth.stamps.end() || *it > frame.timestamp + kFolderStampTolerance) {
      throw InputError(file.string(), "no pose within 1e-6 s of frame '" + frame.name +
                                          "' (every frame of frames.csv needs one)");
    }
    poses.push_back(truth.poses[static_cast<std::size_t>(it - truth.stamps.begin())]);
  }
  return poses;
}

}  // namespace

Sequence read_folder_format(const fs::path& dir, const ReadOptions& options) {
  const fs::path list = dir / "frames.csv";
  require_file(list, "a generic folder lists its images in frames.csv, header filename,timestamp");
  const Csv csv = read_csv(list.string());
  const std::size_t name_column = csv.require_column("filename");
  const std::size_t stamp_column = csv.require_column("timestamp");

  Sequence sequence = new_sequence(list, dir.filename().string());
  std::optional<double> previous;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const std::string where = at_line(list.string(), csv.rows[r].number);
    const std::string& name = csv.fields[r][name_column];
    if (name.empty()) throw InputError(where, "row without a filename");
    const double stamp = next_stamp(csv.fields[r][stamp_column], where, name, previous);
    sequence.frames.push_back({stamp, (dir / "images" / name).string(), name});
  }
  keep_selected(sequence, options);

  const fs::path truth_file = dir / "groundtruth.txt";
  if (fs::exists(truth_file)) {
    const Trajectory truth = read_trajectories(truth_file.string(), TrajectoryFormat::tum).front();
    sequence.ground_truth = poses_at_stamps(truth, sequence.frames, truth_file);
  }
  const std::string camera_file = find_camera_file(dir.string());
  sequence.camera = read_camera_json(camera_file);
  return finish_sequence(std::move(sequence), camera_file);
}

void write_folder_metadata(const std::string& dir, const Sequence& sequence) {
  const fs::path folder(dir);
  const fs::path list = folder / "frames.csv";
  std::ofstream out(list);
  out << "filename,timestamp\n";
  for (const Frame& frame : sequence.frames) {
    if (frame.name.find(',') != std::string::npos) {
      throw InputError(list.string(), "frame name '" + frame.name + "' contains a comma");
    }
    out << frame.name << ',' << format_number(frame.timestamp) << '\n';
  }
  out.close();
  if (!out) throw InputError(list.string(), "cannot write");
  write_camera_json((folder / "camera.json").string(), sequence.camera);

  const fs::path truth_file = folder / "groundtruth.txt";
  if (!sequence.ground_truth) {
    fs::remove(truth_file);
    return;
  }
  Trajectory truth;
  truth.id = sequence.id;
  truth.poses = *sequence.ground_truth;
  for (const Frame& frame : sequence.frames) {
    truth.stamps.push_back(frame.timestamp);
    truth.names.push_back(frame.name);
  }
  write_trajectories(truth_file.string(), {truth}, TrajectoryFormat::tum);
}

}  // namespace matchloc::io
