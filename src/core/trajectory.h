#pragma once

#include <string>
#include <vector>

#include "core/pose.h"

namespace matchloc {

// A timed sequence of poses world_from_camera (the camera's pose in the world, as TUM and
// KITTI files store it). `id` names one trajectory of a multi-trajectory file (the challenge
// CSV's TrajectoryId); `names` optionally carries the image filename of each pose.
struct Trajectory {
  std::string id;
  std::vector<double> stamps;
  std::vector<Pose> poses;
  std::vector<std::string> names;

  std::size_t size() const { return poses.size(); }
  bool empty() const { return poses.empty(); }
};

// Composes relative motions camera_{i+1}_from_camera_i into world_from_camera poses, the first
// camera being the world frame.
std::vector<Pose> compose_relative(const std::vector<Pose>& next_from_prev);
// The inverse of compose_relative: relative motions camera_{i+1}_from_camera_i.
std::vector<Pose> relative_motions(const std::vector<Pose>& world_from_camera);

}  // namespace matchloc
