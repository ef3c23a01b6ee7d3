#pragma once

#include <string>
#include <vector>

#include "core/trajectory.h"

namespace matchloc::eval {

// Index pairs: pose reference[k] goes with pose estimate[k].
struct Association {
  std::vector<std::size_t> reference, estimate;
  std::size_t size() const { return reference.size(); }
};

// evo's associate_trajectories (offset 0): each pose of the trajectory with fewer poses (the
// estimate on equal counts), in order, takes the first pose of the other with the nearest
// timestamp, if within max_diff seconds. A pose may be taken more than once. Stamps must be
// sorted (non-decreasing).
Association associate_by_time(const std::vector<double>& reference_stamps,
                              const std::vector<double>& estimate_stamps, double max_diff);

// How the report pairs estimated poses with ground-truth poses.
enum class PoseMatching { automatic, by_name, by_timestamp, by_index };
PoseMatching parse_pose_matching(const std::string& name);  // "auto", "name", "timestamp", "index"
std::string to_string(PoseMatching matching);               // "auto", "name", "timestamp", "index"

// Pairs every pose of `estimate` with one of `ground_truth`. automatic = by name when both carry
// names, else by timestamp. By timestamp, the nearest ground-truth stamp within max_time_diff;
// by index, both must have the same number of poses (KITTI files have no timestamps). Throws
// InputError naming the trajectory and the first estimated pose that has no partner; ground-truth
// poses without an estimate are allowed (the caller reports how many were matched).
Association match_poses(const Trajectory& ground_truth, const Trajectory& estimate,
                        PoseMatching matching, double max_time_diff);

// The mode automatic resolves to for these two trajectories.
PoseMatching resolve_matching(const Trajectory& ground_truth, const Trajectory& estimate,
                              PoseMatching matching);

}  // namespace matchloc::eval
