// The AISG-SLA challenge CSV: one sequence per TrajectoryId, ground truth from the pose columns.
#include <algorithm>
#include <map>

#include "core/error.h"
#include "io/readers.h"
#include "io/text.h"
#include "io/trajectory_io.h"

namespace matchloc::io {
namespace {

const std::vector<std::string> kAisgPoseColumns = {"Easting", "Northing", "Height",
                                                   "Roll",    "Pitch",    "Yaw"};

fs::path find_aisg_image(const fs::path& dir, const std::string& trajectory, const Frame& frame) {
  const std::vector<fs::path> candidates = {dir / frame.name, dir / "images" / frame.name,
                                            dir / trajectory / frame.name};
  for (const auto& candidate : candidates) {
    std::error_code error;  // a name too long for the file system is a missing image too
    if (fs::is_regular_file(candidate, error)) return candidate;
  }
  throw InputError(candidates.front().string(),
                   "image of frame '" + frame.name + "' of trajectory " + trajectory +
                       " is missing (also looked in images/ and " + trajectory + "/)");
}

// Ground truth from the pose columns, through the trajectory reader (the challenge's angles).
void attach_aisg_truth(std::vector<Sequence>& sequences, const fs::path& file) {
  std::map<std::string, Trajectory> by_id;
  for (Trajectory& trajectory : read_trajectories(file.string(), TrajectoryFormat::aisg)) {
    by_id[trajectory.id] = std::move(trajectory);
  }
  for (Sequence& sequence : sequences) {
    const auto found = by_id.find(sequence.id);
    if (found == by_id.end()) {
      throw InputError(file.string(), "no poses read for trajectory " + sequence.id);
    }
    const Trajectory& truth = found->second;
    if (truth.size() != sequence.frames.size()) {
      throw InputError(file.string(), "trajectory " + sequence.id + ": " +
                                          std::to_string(truth.size()) + " poses for " +
                                          std::to_string(sequence.frames.size()) + " frames");
    }
    sequence.ground_truth = truth.poses;
  }
}

}  // namespace

std::vector<Sequence> read_aisg_format(const fs::path& file, const ReadOptions& options) {
  require_file(file, "the challenge CSV");
  const Csv csv = read_csv(file.string());
  const std::size_t name_column = csv.require_column("Filename");
  const std::size_t id_column = csv.require_column("TrajectoryId");
  const std::size_t stamp_column = csv.require_column("Timestamp");
  const bool has_poses = std::all_of(kAisgPoseColumns.begin(), kAisgPoseColumns.end(),
                                     [&](const std::string& c) { return csv.column(c); });

  std::vector<Sequence> sequences;
  std::map<std::string, std::size_t> index_of_id;
  std::map<std::string, std::optional<double>> previous_of_id;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const std::string where = at_line(file.string(), csv.rows[r].number);
    const std::string& name = csv.fields[r][name_column];
    const std::string& id = csv.fields[r][id_column];
    if (name.empty() || id.empty()) {
      throw InputError(where, "row without a Filename or TrajectoryId");
    }
    const double stamp = next_stamp(csv.fields[r][stamp_column], where, name, previous_of_id[id]);
    if (index_of_id.emplace(id, sequences.size()).second) {
      sequences.push_back(new_sequence(file, id));
    }
    sequences[index_of_id[id]].frames.push_back({stamp, "", name});
  }
  if (sequences.empty()) throw InputError(file.string(), "lists no frames");
  if (has_poses) attach_aisg_truth(sequences, file);

  const fs::path dir = file.parent_path();
  const std::string camera_file = find_camera_file(dir.string());
  const Camera camera = read_camera_json(camera_file);
  for (Sequence& sequence : sequences) {
    keep_selected(sequence, options);
    for (Frame& frame : sequence.frames) {
      frame.image_path = find_aisg_image(dir, sequence.id, frame).string();
    }
    sequence.camera = camera;
    sequence = finish_sequence(std::move(sequence), camera_file);
  }
  return sequences;
}

}  // namespace matchloc::io
