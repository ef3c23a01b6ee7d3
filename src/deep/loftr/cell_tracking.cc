#include "deep/loftr/cell_tracking.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace matchloc::deep::loftr {
namespace {

const cv::Size kWindow(21, 21);
// Three levels above the image: a start up to a cell off (the coarse match's error) is well
// within the window's reach at the top.
constexpr int kPyramidLevels = 3;
const cv::TermCriteria kStop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
constexpr float kMinCornerQuality = 0.01f;  // of the image's strongest corner, as in OpenCV's GFTT
constexpr float kMaxForwardBackwardPx = 1.f;

}  // namespace

cv::Point2f CellGrid::corner(int64_t token) const {
  const auto width = static_cast<int64_t>(size.width);
  return cv::Point2f(static_cast<float>(token % width), static_cast<float>(token / width)) *
         static_cast<float>(cell);
}

TrackingFrame make_tracking_frame(const cv::Mat& gray, const cv::Mat& mask, const CellGrid& grid) {
  TrackingFrame frame;
  cv::buildOpticalFlowPyramid(gray, frame.pyramid, kWindow, kPyramidLevels);
  cv::Mat strength;
  cv::cornerMinEigenVal(gray, strength, 3);
  if (!mask.empty()) strength.setTo(0, mask == 0);
  double strongest = 0;
  cv::minMaxLoc(strength, nullptr, &strongest);
  const double min_strength = std::max(kMinCornerQuality * strongest, 1e-12);

  const int half = grid.cell / 2;
  frame.corners.resize(static_cast<std::size_t>(grid.size.area()));
  for (int token = 0; token < grid.size.area(); ++token) {
    const cv::Point2f corner = grid.corner(token);
    for (int quarter = 0; quarter < 4; ++quarter) {
      const cv::Rect area(static_cast<int>(corner.x) + half * (quarter % 2),
                          static_cast<int>(corner.y) + half * (quarter / 2), half, half);
      double peak = 0;
      cv::Point at;
      cv::minMaxLoc(strength(area), nullptr, &peak, nullptr, &at);
      if (peak >= min_strength)
        frame.corners[static_cast<std::size_t>(token)].emplace_back(at + area.tl());
    }
  }
  return frame;
}

std::vector<Match> track_cells(const TrackingFrame& a, const CellGrid& grid_a,
                               const TrackingFrame& b, const CellGrid& grid_b,
                               const std::vector<CellMatch>& matches) {
  std::vector<cv::Point2f> start, guess;
  std::vector<float> confidence;
  for (const CellMatch& match : matches) {
    const cv::Point2f shift = grid_b.corner(match.j) - grid_a.corner(match.i);
    for (const cv::Point2f& corner : a.corners[static_cast<std::size_t>(match.i)]) {
      start.push_back(corner);
      guess.push_back(corner + shift);
      confidence.push_back(match.confidence);
    }
  }
  if (start.empty()) return {};
  std::vector<cv::Point2f> tracked = guess, back = start;
  std::vector<unsigned char> forward_ok, backward_ok;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(a.pyramid, b.pyramid, start, tracked, forward_ok, error, kWindow,
                           kPyramidLevels, kStop, cv::OPTFLOW_USE_INITIAL_FLOW);
  cv::calcOpticalFlowPyrLK(b.pyramid, a.pyramid, tracked, back, backward_ok, error, kWindow,
                           kPyramidLevels, kStop, cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<Match> result;
  const float reach = static_cast<float>(grid_b.cell);
  for (std::size_t k = 0; k < start.size(); ++k) {
    if (!forward_ok[k] || !backward_ok[k]) continue;
    if (cv::norm(back[k] - start[k]) > kMaxForwardBackwardPx) continue;
    // A track that left the matched cell's neighbourhood followed something else.
    if (cv::norm(tracked[k] - guess[k]) > reach) continue;
    result.push_back({start[k], tracked[k], confidence[k]});
  }
  return result;
}

}  // namespace matchloc::deep::loftr
