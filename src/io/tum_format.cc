// TUM RGB-D: rgb.txt, camera.json beside it, optional groundtruth.txt.
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "io/readers.h"
#include "io/text.h"
#include "io/trajectory_io.h"

namespace matchloc::io {
namespace {

// TUM's mocap runs at 100 Hz: poses further apart than this are a dropout, not interpolated
// across, and a frame farther than this from every pose has no ground truth.
constexpr double kTumMaxPoseGap = 0.1;

// The pose at `stamp`: interpolated between the poses around it, else the nearest one.
std::optional<Pose> pose_near(const Trajectory& truth, double stamp) {
  const auto& stamps = truth.stamps;
  const std::size_t after = static_cast<std::size_t>(
      std::upper_bound(stamps.begin(), stamps.end(), stamp) - stamps.begin());
  if (after > 0 && after < stamps.size() && stamps[after] - stamps[after - 1] <= kTumMaxPoseGap) {
    const Pose& a = truth.poses[after - 1];
    const Pose& b = truth.poses[after];
    const double w = (stamp - stamps[after - 1]) / (stamps[after] - stamps[after - 1]);
    return Pose::from_quaternion(a.quaternion().slerp(w, b.quaternion()), (1 - w) * a.t + w * b.t);
  }
  std::optional<std::size_t> nearest;
  for (std::size_t i : {after - 1, after}) {  // after - 1 wraps around when after == 0
    if (i < stamps.size() && std::abs(stamps[i] - stamp) <= kTumMaxPoseGap &&
        (!nearest || std::abs(stamps[i] - stamp) < std::abs(stamps[*nearest] - stamp))) {
      nearest = i;
    }
  }
  if (!nearest) return std::nullopt;
  return truth.poses[*nearest];
}

}  // namespace

Sequence read_tum_format(const fs::path& dir, const ReadOptions& options) {
  const fs::path list = dir / "rgb.txt";
  require_file(list, "a TUM RGB-D folder lists its images in rgb.txt");
  Sequence sequence = new_sequence(list, dir.filename().string());
  std::optional<double> previous;
  for (const TextLine& line : read_content_lines(list.string())) {
    const std::string where = at_line(list.string(), line.number);
    const auto fields = split_whitespace(line.text);
    if (fields.size() != 2) throw InputError(where, "expected 'timestamp filename'");
    const std::string name(fields[1]);
    const double stamp = next_stamp(fields[0], where, name, previous);
    sequence.frames.push_back({stamp, (dir / name).string(), name});
  }
  keep_selected(sequence, options);

  const fs::path truth_file = dir / "groundtruth.txt";
  if (fs::exists(truth_file)) {
    // Published TUM ground truth repeats a timestamp here and there (fr2/desk); evo accepts it.
    const Trajectory truth =
        read_trajectories(truth_file.string(), TrajectoryFormat::tum, StampOrder::non_decreasing)
            .front();
    std::vector<Pose> poses;
    for (const Frame& frame : sequence.frames) {
      const auto pose = pose_near(truth, frame.timestamp);
      if (!pose) {
        throw InputError(truth_file.string(),
                         "no pose within 0.1 s of frame '" + frame.name +
                             "' (remove the file to run without ground truth)");
      }
      poses.push_back(*pose);
    }
    sequence.ground_truth = std::move(poses);
  }
  const std::string camera_file = find_camera_file(dir.string());
  sequence.camera = read_camera_json(camera_file);
  return finish_sequence(std::move(sequence), camera_file);
}

}  // namespace matchloc::io
