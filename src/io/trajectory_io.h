#pragma once

#include <string>
#include <vector>

#include "core/trajectory.h"

namespace matchloc::io {

// Pose-file formats: TUM (`timestamp tx ty tz qx qy qz qw`), KITTI (12 numbers of the 3x4
// world_from_camera matrix per line, no timestamps) and the challenge CSV
// (`Filename,TrajectoryId,Timestamp,Easting,Northing,Height,Roll,Pitch,Yaw`, degrees,
// q = q_z(yaw) q_y(pitch) q_x(roll), several trajectories per file).
enum class TrajectoryFormat { automatic, tum, kitti, aisg };
// "auto", "tum", "kitti", "aisg"; throws InputError for anything else.
TrajectoryFormat parse_trajectory_format(const std::string& name);
std::string to_string(TrajectoryFormat format);

// Reads the first pose line of the file: a CSV header is the challenge format, 12 numbers KITTI,
// 8 numbers TUM. Throws InputError when the file is missing, empty or none of these.
TrajectoryFormat detect_trajectory_format(const std::string& path);

// What the readers accept between consecutive timestamps of one trajectory. Strict by default:
// a duplicate stamp usually means a broken file. Some published ground truth (TUM fr2/desk)
// does repeat a stamp, which evo accepts.
enum class StampOrder { strictly_increasing, non_decreasing };

// Reads all trajectories in a file (one for TUM and KITTI; the challenge CSV's rows grouped by
// TrajectoryId in order of first appearance). KITTI matrices are used as stored, TUM quaternions
// are normalised, lines starting with `#` and blank lines are skipped. KITTI poses get their
// index as timestamp. Throws InputError naming the file, the line and the problem for a missing
// or empty file, non-numeric or non-finite values, wrong column counts, a zero quaternion, and
// timestamps out of `order`.
std::vector<Trajectory> read_trajectories(const std::string& path,
                                          TrajectoryFormat format = TrajectoryFormat::automatic,
                                          StampOrder order = StampOrder::strictly_increasing);

// Writes every number with the shortest decimal form that reads back to the same double, so a
// written file reads back bit-identical (rotations: to rounding of the quaternion or Euler
// conversion). TUM and KITTI hold one trajectory: more throw InputError, as does a file that
// cannot be written. The challenge CSV writes each trajectory's id (an empty one as "0") and
// its names (empty when it has none).
void write_trajectories(const std::string& path, const std::vector<Trajectory>& trajectories,
                        TrajectoryFormat format);
// One pose as a line of a TUM file ("timestamp tx ty tz qx qy qz qw", qw >= 0), no newline.
std::string tum_line(double stamp, const Pose& pose);

// The challenge's Euler convention, angles in degrees: R = R_z(yaw) R_y(pitch) R_x(roll).
Pose pose_from_aisg(double easting, double northing, double height, double roll_deg,
                    double pitch_deg, double yaw_deg);
// The inverse of pose_from_aisg's rotation; pitch in [-90, 90], roll = 0 at gimbal lock.
void aisg_angles_deg(const Eigen::Matrix3d& R, double& roll_deg, double& pitch_deg,
                     double& yaw_deg);

}  // namespace matchloc::io
