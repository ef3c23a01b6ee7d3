// Internal to deep/loftr (OpenCV only): sub-pixel refinement of coarse cell matches. A coarse
// match says that cell i of image a shows what cell j of image b shows, to a cell (16 px); the
// strongest corners inside cell i are tracked into b with pyramidal Lucas-Kanade, started at
// the cells' displacement, and kept when tracking back lands where they started.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "matching/matcher.h"

namespace matchloc::deep::loftr {

// The coarse grid of an image: cells of cell x cell pixels from the top-left corner.
struct CellGrid {
  int cell = 16;
  cv::Size size;  // cells across and down

  cv::Point2f corner(int64_t token) const;  // top-left pixel of the cell (token y * w + x)
  cv::Point2f centre(int64_t token) const { return corner(token) + cv::Point2f(0.5f, 0.5f) * cell; }
};

// What tracking needs of one frame, computed once per frame.
struct TrackingFrame {
  std::vector<cv::Mat> pyramid;  // cv::buildOpticalFlowPyramid with derivatives
  // Per cell (token index): up to one corner in each quarter of the cell, where the smaller
  // eigenvalue of the structure tensor peaks (and at least 1 % of the image's strongest), and
  // the mask allows.
  std::vector<std::vector<cv::Point2f>> corners;
};

TrackingFrame make_tracking_frame(const cv::Mat& gray, const cv::Mat& mask, const CellGrid& grid);

struct CellMatch {
  int64_t i = 0, j = 0;  // tokens of image a and b
  float confidence = 0;
};

// The corners of each matched cell i of a tracked into b; matches keep their cell's confidence.
std::vector<Match> track_cells(const TrackingFrame& a, const CellGrid& grid_a,
                               const TrackingFrame& b, const CellGrid& grid_b,
                               const std::vector<CellMatch>& matches);

}  // namespace matchloc::deep::loftr
