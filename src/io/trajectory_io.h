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
TrajectoryFormat parse_trajectory_format(const std::string& name);  // throws InputError

// Reads all trajectories in a file (one for TUM and KITTI). Throws InputError naming the file,
// the line and the problem for NaN, wrong column counts, unsorted or duplicate timestamps.
std::vector<Trajectory> read_trajectories(const std::string& path,
                                          TrajectoryFormat format = TrajectoryFormat::automatic);
void write_trajectories(const std::string& path, const std::vector<Trajectory>& trajectories,
                        TrajectoryFormat format);

// The challenge's Euler convention, angles in degrees.
Pose pose_from_aisg(double easting, double northing, double height, double roll_deg,
                    double pitch_deg, double yaw_deg);
void aisg_angles_deg(const Eigen::Matrix3d& R, double& roll_deg, double& pitch_deg,
                     double& yaw_deg);

}  // namespace matchloc::io
