// depth: scattered values (depths at triangulated points, displacements at matches) spread over
// the whole image, for the dense depth and flow inputs of the refiner.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace matchloc {

// The method (fast: O(points + pixels), a few milliseconds per image): the points' values are
// reduced to a robust median per `cell_px` cell (outliers among a cell's points do not move it),
// the cell grid is filled by normalised convolution (a Gaussian of `smooth_cells` cells over the
// medians, divided by the same Gaussian over the cells that have one), and the grid is
// interpolated bilinearly to full resolution. A pixel farther than `max_distance_px` from every
// point is unknown.
struct DensifyOptions {
  int cell_px = 8;
  double smooth_cells = 1.0;
  double max_distance_px = 24;
  // Throws InputError naming the option that is out of range.
  void validate() const;
};

// values: points.size() rows of `channels` CV_32F columns. Returns a CV_32FC(channels) image of
// `size` with NaN in every channel where the value is unknown.
cv::Mat densify(const std::vector<cv::Point2f>& points, const cv::Mat& values, cv::Size size,
                const DensifyOptions& options = {});

}  // namespace matchloc
