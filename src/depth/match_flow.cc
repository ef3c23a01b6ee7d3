#include "depth/match_flow.h"

#include <stdexcept>

namespace matchloc {

cv::Mat flow_from_matches(const std::vector<Match>& matches, const std::vector<int>& use,
                          cv::Size size, const DensifyOptions& options) {
  std::vector<cv::Point2f> points;
  cv::Mat values(static_cast<int>(use.size()), 2, CV_32F);
  for (std::size_t k = 0; k < use.size(); ++k) {
    const int i = use[k];
    if (i < 0 || i >= static_cast<int>(matches.size()))
      throw std::invalid_argument("flow_from_matches: an index outside the matches");
    const Match& m = matches[static_cast<std::size_t>(i)];
    points.push_back(m.a);
    values.at<float>(static_cast<int>(k), 0) = m.b.x - m.a.x;
    values.at<float>(static_cast<int>(k), 1) = m.b.y - m.a.y;
  }
  return densify(points, values, size, options);
}

}  // namespace matchloc
