#include "eval/association.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>

#include "core/error.h"

namespace matchloc::eval {
namespace {

// The first index m minimising |value - sorted[m]| (numpy.argmin's tie rule); sorted non-empty.
std::size_t nearest_index(const std::vector<double>& sorted, double value) {
  const auto above = std::lower_bound(sorted.begin(), sorted.end(), value);
  std::size_t m = static_cast<std::size_t>(above - sorted.begin());
  if (m == sorted.size() || (m > 0 && value - sorted[m - 1] <= sorted[m] - value)) --m;
  // Equal stamps (and, in theory, differences that round alike) tie: take the first.
  while (m > 0 && std::abs(value - sorted[m - 1]) == std::abs(value - sorted[m])) --m;
  return m;
}

bool has_names(const Trajectory& trajectory) {
  return !trajectory.names.empty() && trajectory.names.size() == trajectory.size() &&
         std::none_of(trajectory.names.begin(), trajectory.names.end(),
                      [](const std::string& name) { return name.empty(); });
}

// "trajectory 7: " before a message about one trajectory of several; nothing for a lone one.
std::string trajectory_prefix(const Trajectory& trajectory) {
  return trajectory.id.empty() ? std::string() : "trajectory " + trajectory.id + ": ";
}

// The shortest form that reads back as the same double: 1e-06, not 9.9999999999999995e-07.
std::string format_seconds(double value) {
  std::array<char, 32> buffer{};
  return std::string(buffer.data(),
                     std::to_chars(buffer.data(), buffer.data() + buffer.size(), value).ptr);
}

Association match_by_name(const Trajectory& ground_truth, const Trajectory& estimate) {
  std::map<std::string, std::size_t> index_of_name;
  for (std::size_t k = 0; k < ground_truth.size(); ++k) {
    if (!index_of_name.emplace(ground_truth.names[k], k).second) {
      throw InputError("", trajectory_prefix(estimate) + "the ground-truth name '" +
                               ground_truth.names[k] + "' appears twice");
    }
  }
  Association association;
  for (std::size_t k = 0; k < estimate.size(); ++k) {
    const auto found = index_of_name.find(estimate.names[k]);
    if (found == index_of_name.end()) {
      throw InputError("", trajectory_prefix(estimate) + "the estimated pose '" +
                               estimate.names[k] + "' has no ground-truth pose of that name");
    }
    association.reference.push_back(found->second);
    association.estimate.push_back(k);
  }
  return association;
}

Association match_by_timestamp(const Trajectory& ground_truth, const Trajectory& estimate,
                               double max_time_diff) {
  if (ground_truth.stamps.size() != ground_truth.size() ||
      estimate.stamps.size() != estimate.size()) {
    throw InputError(
        "", trajectory_prefix(estimate) + "matching by timestamp needs a timestamp for every pose");
  }
  Association association;
  for (std::size_t k = 0; k < estimate.size(); ++k) {
    const double stamp = estimate.stamps[k];
    const std::size_t m = nearest_index(ground_truth.stamps, stamp);
    if (!(std::abs(ground_truth.stamps[m] - stamp) <= max_time_diff)) {
      throw InputError(
          "", trajectory_prefix(estimate) + "the estimated pose at t = " + format_seconds(stamp) +
                  " s has no ground-truth pose within " + format_seconds(max_time_diff) +
                  " s (nearest: " + format_seconds(ground_truth.stamps[m]) + " s)");
    }
    association.reference.push_back(m);
    association.estimate.push_back(k);
  }
  return association;
}

Association match_by_index(const Trajectory& ground_truth, const Trajectory& estimate) {
  if (ground_truth.size() != estimate.size()) {
    throw InputError("", trajectory_prefix(estimate) +
                             "poses without timestamps or names (KITTI) are matched by index, "
                             "but the ground truth has " +
                             std::to_string(ground_truth.size()) + " poses and the estimate " +
                             std::to_string(estimate.size()));
  }
  Association association;
  for (std::size_t k = 0; k < estimate.size(); ++k) {
    association.reference.push_back(k);
    association.estimate.push_back(k);
  }
  return association;
}

}  // namespace

Association associate_by_time(const std::vector<double>& reference_stamps,
                              const std::vector<double>& estimate_stamps, double max_diff) {
  const bool estimate_is_longer = estimate_stamps.size() > reference_stamps.size();
  const std::vector<double>& shorter = estimate_is_longer ? reference_stamps : estimate_stamps;
  const std::vector<double>& longer = estimate_is_longer ? estimate_stamps : reference_stamps;
  Association association;
  if (longer.empty()) return association;
  for (std::size_t k = 0; k < shorter.size(); ++k) {
    const std::size_t m = nearest_index(longer, shorter[k]);
    if (std::abs(shorter[k] - longer[m]) > max_diff) continue;
    association.reference.push_back(estimate_is_longer ? k : m);
    association.estimate.push_back(estimate_is_longer ? m : k);
  }
  return association;
}

PoseMatching parse_pose_matching(const std::string& name) {
  for (const PoseMatching matching : {PoseMatching::automatic, PoseMatching::by_name,
                                      PoseMatching::by_timestamp, PoseMatching::by_index}) {
    if (to_string(matching) == name) return matching;
  }
  throw InputError("",
                   "unknown pose matching '" + name + "' (known: auto, name, timestamp, index)");
}

std::string to_string(PoseMatching matching) {
  switch (matching) {
    case PoseMatching::automatic:
      return "auto";
    case PoseMatching::by_name:
      return "name";
    case PoseMatching::by_timestamp:
      return "timestamp";
    case PoseMatching::by_index:
      return "index";
  }
  return "unknown";
}

PoseMatching resolve_matching(const Trajectory& ground_truth, const Trajectory& estimate,
                              PoseMatching matching) {
  if (matching != PoseMatching::automatic) return matching;
  if (has_names(ground_truth) && has_names(estimate)) return PoseMatching::by_name;
  return PoseMatching::by_timestamp;
}

Association match_poses(const Trajectory& ground_truth, const Trajectory& estimate,
                        PoseMatching matching, double max_time_diff) {
  if (ground_truth.empty() || estimate.empty()) {
    throw InputError("", trajectory_prefix(estimate) + "no poses to match");
  }
  switch (resolve_matching(ground_truth, estimate, matching)) {
    case PoseMatching::by_name:
      if (!has_names(ground_truth) || !has_names(estimate)) {
        throw InputError("", trajectory_prefix(estimate) +
                                 "matching by name needs a name for every pose of both files");
      }
      return match_by_name(ground_truth, estimate);
    case PoseMatching::by_index:
      return match_by_index(ground_truth, estimate);
    case PoseMatching::by_timestamp:
    case PoseMatching::automatic:
      break;
  }
  return match_by_timestamp(ground_truth, estimate, max_time_diff);
}

}  // namespace matchloc::eval
