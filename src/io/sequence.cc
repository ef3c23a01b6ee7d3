// The sequence readers. Each one lists a source's frames (checking timestamps as it parses, so
// errors name the line), keeps the frames --every/--phase select, attaches ground truth to the
// kept frames, and hands over to finish_sequence for the checks all formats share.
#include "io/sequence.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/error.h"
#include "io/image.h"
#include "io/text.h"
#include "io/trajectory_io.h"

namespace matchloc::io {
namespace {

namespace fs = std::filesystem;

constexpr double kFolderStampTolerance = 1e-6;  // s, frames.csv against groundtruth.txt
// TUM's mocap runs at 100 Hz: poses further apart than this are a dropout, not interpolated
// across, and a frame farther than this from every pose has no ground truth.
constexpr double kTumMaxPoseGap = 0.1;

// Parses the timestamp of frame `name` and checks that it comes after `previous`, which it then
// becomes. Timestamps must increase strictly: the pipeline divides by the interval between frames.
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

// --- shared steps ----------------------------------------------------------------------------

Sequence new_sequence(const fs::path& source, const std::string& id) {
  Sequence sequence;
  sequence.id = id;
  sequence.source = source.string();
  return sequence;
}

// Keeps the frames (and ground truth, when already attached) that --every/--phase select.
void keep_selected(Sequence& sequence, const ReadOptions& options) {
  if (sequence.frames.empty()) throw InputError(sequence.source, "lists no frames");
  const auto kept = subsample_indices(sequence.frames.size(), options.every, options.phase);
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

// Checks that every kept frame has its image, takes the image size from the first one and
// validates the camera against it.
Sequence finish_sequence(Sequence sequence, const std::string& camera_file) {
  for (const Frame& frame : sequence.frames) {
    if (!fs::is_regular_file(frame.image_path)) {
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
  camera.validate(camera_file);
  return sequence;
}

// --- generic folder --------------------------------------------------------------------------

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

std::vector<Sequence> read_folder(const fs::path& dir, const ReadOptions& options) {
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
  return {finish_sequence(std::move(sequence), camera_file)};
}

// --- KITTI odometry --------------------------------------------------------------------------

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

std::vector<Sequence> read_kitti(const fs::path& path, const ReadOptions& options) {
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
  return {finish_sequence(std::move(sequence), calib_file.string())};
}

// --- TUM RGB-D -------------------------------------------------------------------------------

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

std::vector<Sequence> read_tum(const fs::path& dir, const ReadOptions& options) {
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
  return {finish_sequence(std::move(sequence), camera_file)};
}

// --- AISG-SLA challenge CSV ------------------------------------------------------------------

const std::vector<std::string> kAisgPoseColumns = {"Easting", "Northing", "Height",
                                                   "Roll",    "Pitch",    "Yaw"};

fs::path find_aisg_image(const fs::path& dir, const std::string& trajectory, const Frame& frame) {
  const std::vector<fs::path> candidates = {dir / frame.name, dir / "images" / frame.name,
                                            dir / trajectory / frame.name};
  for (const auto& candidate : candidates) {
    if (fs::is_regular_file(candidate)) return candidate;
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

std::vector<Sequence> read_aisg(const fs::path& file, const ReadOptions& options) {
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

}  // namespace

InputFormat parse_input_format(const std::string& name) {
  static const std::map<std::string, InputFormat> formats = {{"auto", InputFormat::automatic},
                                                             {"folder", InputFormat::folder},
                                                             {"kitti", InputFormat::kitti},
                                                             {"tum", InputFormat::tum},
                                                             {"aisg", InputFormat::aisg}};
  const auto it = formats.find(name);
  if (it == formats.end()) {
    throw InputError("--format", "unknown input format '" + name +
                                     "' (expected auto, folder, kitti, tum or aisg)");
  }
  return it->second;
}

InputFormat detect_input_format(const std::string& path) {
  const fs::path input(path);
  if (!fs::exists(input)) throw InputError(path, "does not exist");
  if (!fs::is_directory(input)) {
    if (lower(input.extension().string()) == ".csv") return InputFormat::aisg;
    throw InputError(path,
                     "cannot tell the input format: a file must be a challenge .csv; "
                     "for the other formats pass the folder");
  }
  if (fs::is_empty(input)) throw InputError(path, "folder is empty");
  if (fs::exists(input / "rgb.txt")) return InputFormat::tum;
  if (is_kitti_sequence(input) || fs::is_directory(input / "sequences") ||
      !kitti_sequences_in(input).empty()) {
    return InputFormat::kitti;
  }
  if (fs::exists(input / "frames.csv")) return InputFormat::folder;
  throw InputError(path,
                   "cannot tell the input format: looked for rgb.txt (tum), calib.txt + "
                   "times.txt or sequences/ (kitti), frames.csv (folder) or a .csv file "
                   "(aisg); pass --format to choose");
}

std::vector<Sequence> read_sequences(const std::string& path, const ReadOptions& options) {
  const InputFormat format =
      options.format == InputFormat::automatic ? detect_input_format(path) : options.format;
  switch (format) {
    case InputFormat::folder:
      return read_folder(path, options);
    case InputFormat::kitti:
      return read_kitti(path, options);
    case InputFormat::tum:
      return read_tum(path, options);
    case InputFormat::aisg:
      return read_aisg(path, options);
    case InputFormat::automatic:
      break;
  }
  throw std::logic_error("read_sequences: unhandled input format");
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
