#include "io/trajectory_io.h"

#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "core/error.h"
#include "io/text.h"

namespace matchloc::io {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;

constexpr std::array<std::pair<TrajectoryFormat, const char*>, 4> kFormatNames = {{
    {TrajectoryFormat::automatic, "auto"},
    {TrajectoryFormat::tum, "tum"},
    {TrajectoryFormat::kitti, "kitti"},
    {TrajectoryFormat::aisg, "aisg"},
}};

const std::array<const char*, 9> kAisgColumns = {"Filename", "TrajectoryId", "Timestamp",
                                                 "Easting",  "Northing",     "Height",
                                                 "Roll",     "Pitch",        "Yaw"};

std::string line_prefix(std::size_t line) { return "line " + std::to_string(line) + ": "; }

std::vector<TextLine> read_pose_lines(const std::string& path) {
  std::vector<TextLine> lines = read_content_lines(path);
  if (lines.empty()) throw InputError(path, "the file holds no poses");
  return lines;
}

template <std::size_t N>
std::array<double, N> parse_numbers(const TextLine& line, const std::string& path,
                                    const char* layout) {
  const std::vector<std::string_view> tokens = split_whitespace(line.text);
  if (tokens.size() != N) {
    throw InputError(path, line_prefix(line.number) + "expected " + std::to_string(N) +
                               " numbers (" + layout + "), found " + std::to_string(tokens.size()));
  }
  std::array<double, N> values{};
  for (std::size_t i = 0; i < N; ++i)
    values[i] = parse_number(tokens[i], path, line_prefix(line.number));
  return values;
}

// A trajectory being read, with the file line of each pose for messages.
struct TrajectoryLines {
  Trajectory trajectory;
  std::vector<std::size_t> lines;

  void add(double stamp, const Pose& pose, std::size_t line) {
    trajectory.stamps.push_back(stamp);
    trajectory.poses.push_back(pose);
    lines.push_back(line);
  }
};

void check_stamp_order(const TrajectoryLines& read, const std::string& path, StampOrder order) {
  const std::vector<double>& stamps = read.trajectory.stamps;
  for (std::size_t i = 1; i < stamps.size(); ++i) {
    const bool in_order = order == StampOrder::strictly_increasing ? stamps[i] > stamps[i - 1]
                                                                   : stamps[i] >= stamps[i - 1];
    if (in_order) continue;
    std::ostringstream problem;
    problem.precision(17);
    problem << line_prefix(read.lines[i]) << "timestamp " << stamps[i]
            << (stamps[i] == stamps[i - 1] ? " repeats" : " comes before") << " timestamp "
            << stamps[i - 1] << " of line " << read.lines[i - 1]
            << (read.trajectory.id.empty() ? "" : " (trajectory " + read.trajectory.id + ")")
            << "; timestamps must increase";
    throw InputError(path, problem.str());
  }
}

Trajectory read_tum(const std::vector<TextLine>& lines, const std::string& path, StampOrder order) {
  TrajectoryLines read;
  for (const TextLine& line : lines) {
    const auto v = parse_numbers<8>(line, path, "TUM: timestamp tx ty tz qx qy qz qw");
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    // A norm past the largest double would normalise the quaternion to zero and the rotation,
    // silently, to the identity.
    if (!std::isfinite(q.norm())) {
      throw InputError(path, line_prefix(line.number) + "the quaternion is too large to normalise");
    }
    if (!(q.norm() > 1e-12)) {
      throw InputError(path, line_prefix(line.number) + "the quaternion is zero");
    }
    read.add(v[0], Pose::from_quaternion(q, Eigen::Vector3d(v[1], v[2], v[3])), line.number);
  }
  check_stamp_order(read, path, order);
  return read.trajectory;
}

Trajectory read_kitti(const std::vector<TextLine>& lines, const std::string& path) {
  TrajectoryLines read;
  for (const TextLine& line : lines) {
    const auto v = parse_numbers<12>(line, path, "KITTI: 3x4 matrix, row-major");
    Pose pose;
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) pose.R(row, col) = v[4 * row + col];
      pose.t(row) = v[4 * row + 3];
    }
    read.add(static_cast<double>(read.trajectory.size()), pose, line.number);
  }
  return read.trajectory;
}

std::string aisg_header() {
  std::string header;
  for (const char* column : kAisgColumns) header += std::string(header.empty() ? "" : ",") + column;
  return header;
}

std::vector<Trajectory> read_aisg(const std::vector<TextLine>& lines, const std::string& path,
                                  StampOrder order) {
  const std::vector<std::string_view> header = split(lines.front().text, ',');
  std::array<std::size_t, kAisgColumns.size()> column_of{};
  for (std::size_t c = 0; c < kAisgColumns.size(); ++c) {
    std::size_t found = 0;
    while (found < header.size() && header[found] != kAisgColumns[c]) ++found;
    if (found == header.size()) {
      throw InputError(path, line_prefix(lines.front().number) + "the header lacks column '" +
                                 kAisgColumns[c] + "' (expected " + aisg_header() + ")");
    }
    column_of[c] = found;
  }
  std::vector<TrajectoryLines> trajectories;
  std::map<std::string, std::size_t, std::less<>> index_of_id;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const TextLine& line = lines[i];
    const std::vector<std::string_view> fields = split(line.text, ',');
    if (fields.size() != header.size()) {
      throw InputError(path,
                       line_prefix(line.number) + "expected " + std::to_string(header.size()) +
                           " comma-separated columns, found " + std::to_string(fields.size()));
    }
    const auto field = [&](std::size_t c) { return fields[column_of[c]]; };
    const auto number = [&](std::size_t c) {
      return parse_number(field(c), path, line_prefix(line.number));
    };
    const std::string_view id = field(1);
    if (id.empty()) throw InputError(path, line_prefix(line.number) + "the TrajectoryId is empty");
    auto [it, inserted] = index_of_id.try_emplace(std::string(id), trajectories.size());
    if (inserted) {
      trajectories.emplace_back();
      trajectories.back().trajectory.id = std::string(id);
    }
    TrajectoryLines& read = trajectories[it->second];
    read.add(number(2),
             pose_from_aisg(number(3), number(4), number(5), number(6), number(7), number(8)),
             line.number);
    read.trajectory.names.emplace_back(field(0));
  }
  if (trajectories.empty()) throw InputError(path, "the file holds a header but no poses");
  std::vector<Trajectory> result;
  for (const TrajectoryLines& read : trajectories) {
    check_stamp_order(read, path, order);
    result.push_back(read.trajectory);
  }
  return result;
}

TrajectoryFormat detect_format(const std::vector<TextLine>& lines, const std::string& path) {
  const TextLine& first = lines.front();
  if (first.text.find(',') != std::string::npos) return TrajectoryFormat::aisg;
  const std::size_t columns = split_whitespace(first.text).size();
  if (columns == 12) return TrajectoryFormat::kitti;
  if (columns == 8) return TrajectoryFormat::tum;
  throw InputError(path, line_prefix(first.number) + "cannot tell the format from " +
                             std::to_string(columns) +
                             " columns (TUM has 8, KITTI 12, the challenge CSV a header)");
}

std::string join_numbers(std::initializer_list<double> values, const char* separator) {
  std::string text;
  for (double value : values) {
    if (!text.empty()) text += separator;
    text += format_number(value);
  }
  return text;
}

void write_tum(std::ostream& out, const Trajectory& trajectory) {
  out << "# timestamp tx ty tz qx qy qz qw\n";
  for (std::size_t i = 0; i < trajectory.size(); ++i)
    out << tum_line(trajectory.stamps[i], trajectory.poses[i]) << "\n";
}

void write_kitti(std::ostream& out, const Trajectory& trajectory) {
  for (const Pose& pose : trajectory.poses) {
    const Eigen::Matrix3d& R = pose.R;
    out << join_numbers({R(0, 0), R(0, 1), R(0, 2), pose.t.x(), R(1, 0), R(1, 1), R(1, 2),
                         pose.t.y(), R(2, 0), R(2, 1), R(2, 2), pose.t.z()},
                        " ")
        << "\n";
  }
}

void write_aisg(std::ostream& out, const std::vector<Trajectory>& trajectories,
                const std::string& path) {
  out << aisg_header() << "\n";
  for (const Trajectory& trajectory : trajectories) {
    const std::string id = trajectory.id.empty() ? "0" : trajectory.id;
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
      const std::string name = trajectory.names.empty() ? "" : trajectory.names[i];
      if (name.find_first_of(",\"\n") != std::string::npos ||
          id.find_first_of(",\"\n") != std::string::npos) {
        throw InputError(path, "cannot write '" + name + "' of trajectory '" + id +
                                   "': commas, quotes and newlines do not fit the CSV");
      }
      const Pose& pose = trajectory.poses[i];
      double roll = 0, pitch = 0, yaw = 0;
      aisg_angles_deg(pose.R, roll, pitch, yaw);
      out << name << "," << id << ","
          << join_numbers(
                 {trajectory.stamps[i], pose.t.x(), pose.t.y(), pose.t.z(), roll, pitch, yaw}, ",")
          << "\n";
    }
  }
}

}  // namespace

std::string tum_line(double stamp, const Pose& pose) {
  Eigen::Quaterniond q = pose.quaternion();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return join_numbers({stamp, pose.t.x(), pose.t.y(), pose.t.z(), q.x(), q.y(), q.z(), q.w()}, " ");
}

TrajectoryFormat parse_trajectory_format(const std::string& name) {
  for (const auto& [format, format_name] : kFormatNames) {
    if (name == format_name) return format;
  }
  throw InputError("", "unknown trajectory format '" + name + "' (known: auto, tum, kitti, aisg)");
}

std::string to_string(TrajectoryFormat format) {
  for (const auto& [known, name] : kFormatNames) {
    if (known == format) return name;
  }
  return "unknown";
}

TrajectoryFormat detect_trajectory_format(const std::string& path) {
  return detect_format(read_pose_lines(path), path);
}

std::vector<Trajectory> read_trajectories(const std::string& path, TrajectoryFormat format,
                                          StampOrder order) {
  const std::vector<TextLine> lines = read_pose_lines(path);
  if (format == TrajectoryFormat::automatic) format = detect_format(lines, path);
  if (format == TrajectoryFormat::tum) return {read_tum(lines, path, order)};
  if (format == TrajectoryFormat::kitti) return {read_kitti(lines, path)};
  return read_aisg(lines, path, order);
}

void write_trajectories(const std::string& path, const std::vector<Trajectory>& trajectories,
                        TrajectoryFormat format) {
  if (format == TrajectoryFormat::automatic) {
    throw std::invalid_argument("write_trajectories: choose a format to write " + path);
  }
  if (format != TrajectoryFormat::aisg && trajectories.size() != 1) {
    throw InputError(path, to_string(format) + " holds one trajectory, got " +
                               std::to_string(trajectories.size()) +
                               " (write one file each or use aisg)");
  }
  for (const Trajectory& trajectory : trajectories) {
    const bool stamps_ok =
        format == TrajectoryFormat::kitti || trajectory.stamps.size() == trajectory.size();
    if (!stamps_ok || (!trajectory.names.empty() && trajectory.names.size() != trajectory.size())) {
      throw std::invalid_argument("write_trajectories: trajectory '" + trajectory.id +
                                  "' has not one timestamp (and name, if any) per pose");
    }
  }
  std::ostringstream text;
  if (format == TrajectoryFormat::tum) write_tum(text, trajectories.front());
  if (format == TrajectoryFormat::kitti) write_kitti(text, trajectories.front());
  if (format == TrajectoryFormat::aisg) write_aisg(text, trajectories, path);
  std::ofstream out(path);
  out << text.str();
  if (!out.flush()) throw InputError(path, "cannot write the file");
}

Pose pose_from_aisg(double easting, double northing, double height, double roll_deg,
                    double pitch_deg, double yaw_deg) {
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg / kDegPerRad, Eigen::Vector3d::UnitZ())) *
      Eigen::Quaterniond(Eigen::AngleAxisd(pitch_deg / kDegPerRad, Eigen::Vector3d::UnitY())) *
      Eigen::Quaterniond(Eigen::AngleAxisd(roll_deg / kDegPerRad, Eigen::Vector3d::UnitX()));
  return Pose::from_quaternion(q, Eigen::Vector3d(easting, northing, height));
}

void aisg_angles_deg(const Eigen::Matrix3d& R, double& roll_deg, double& pitch_deg,
                     double& yaw_deg) {
  // R = R_z(yaw) R_y(pitch) R_x(roll): first column (cy cp, sy cp, -sp), last row (.., cp sr, cp
  // cr).
  const double cos_pitch = std::hypot(R(0, 0), R(1, 0));
  pitch_deg = std::atan2(-R(2, 0), cos_pitch) * kDegPerRad;
  if (cos_pitch > 1e-9) {
    roll_deg = std::atan2(R(2, 1), R(2, 2)) * kDegPerRad;
    yaw_deg = std::atan2(R(1, 0), R(0, 0)) * kDegPerRad;
  } else {  // gimbal lock: only yaw - roll (or yaw + roll) is defined; put it all in yaw
    roll_deg = 0;
    yaw_deg = std::atan2(-R(0, 1), R(1, 1)) * kDegPerRad;
  }
}

}  // namespace matchloc::io
