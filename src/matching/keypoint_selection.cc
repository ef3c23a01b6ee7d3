#include "matching/keypoint_selection.h"

#include <algorithm>
#include <map>

namespace matchloc {

std::vector<cv::KeyPoint> spread_keypoints(const std::vector<cv::KeyPoint>& keypoints, int count,
                                           int cell_px) {
  if (static_cast<int>(keypoints.size()) <= count) return keypoints;
  std::map<std::pair<int, int>, std::vector<cv::KeyPoint>> cells;
  for (const cv::KeyPoint& k : keypoints)
    cells[{static_cast<int>(k.pt.y) / cell_px, static_cast<int>(k.pt.x) / cell_px}].push_back(k);
  const auto stronger = [](const cv::KeyPoint& l, const cv::KeyPoint& r) {
    return l.response > r.response;
  };
  for (auto& [cell, members] : cells) std::sort(members.begin(), members.end(), stronger);

  std::vector<cv::KeyPoint> kept;
  for (std::size_t round = 0; static_cast<int>(kept.size()) < count; ++round) {
    std::vector<cv::KeyPoint> candidates;
    for (const auto& [cell, members] : cells)
      if (round < members.size()) candidates.push_back(members[round]);
    std::sort(candidates.begin(), candidates.end(), stronger);
    const std::size_t take =
        std::min(candidates.size(), static_cast<std::size_t>(count) - kept.size());
    kept.insert(kept.end(), candidates.begin(), candidates.begin() + static_cast<long>(take));
  }
  return kept;
}

}  // namespace matchloc
