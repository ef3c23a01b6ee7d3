#include "depth/densify.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/error.h"

namespace matchloc {

void DensifyOptions::validate() const {
  if (cell_px < 1) throw InputError("densify.cell_px", "must be at least 1");
  if (!(smooth_cells > 0)) throw InputError("densify.smooth_cells", "must be positive");
  if (!(max_distance_px > 0)) throw InputError("densify.max_distance_px", "must be positive");
}

cv::Mat densify(const std::vector<cv::Point2f>& points, const cv::Mat& values, cv::Size size,
                const DensifyOptions& options) {
  options.validate();
  if (values.type() != CV_32F || values.rows != static_cast<int>(points.size()) ||
      (values.cols < 1 && !points.empty())) {
    throw std::invalid_argument("densify: values must be CV_32F with one row per point");
  }
  const int channels = std::max(values.cols, 1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(size, CV_32FC(channels), cv::Scalar::all(nan));
  if (points.empty() || size.empty()) return out;

  const int cell = options.cell_px;
  const int gw = (size.width + cell - 1) / cell, gh = (size.height + cell - 1) / cell;
  // Points per cell, then the per-channel median of each cell.
  std::vector<std::vector<int>> members(static_cast<std::size_t>(gw * gh));
  cv::Mat seeds(size, CV_8U, cv::Scalar(255));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point2f& p = points[i];
    const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
    if (x < 0 || y < 0 || x >= size.width || y >= size.height) continue;
    bool finite = true;
    for (int c = 0; c < channels; ++c) finite = finite && std::isfinite(values.at<float>(i, c));
    if (!finite) continue;
    members[static_cast<std::size_t>((y / cell) * gw + x / cell)].push_back(static_cast<int>(i));
    seeds.at<uchar>(y, x) = 0;
  }
  std::vector<cv::Mat> sum(channels), weight(1);
  for (cv::Mat& s : sum) s = cv::Mat::zeros(gh, gw, CV_32F);
  weight[0] = cv::Mat::zeros(gh, gw, CV_32F);
  std::vector<float> buffer;
  for (int gy = 0; gy < gh; ++gy) {
    for (int gx = 0; gx < gw; ++gx) {
      const auto& m = members[static_cast<std::size_t>(gy * gw + gx)];
      if (m.empty()) continue;
      for (int c = 0; c < channels; ++c) {
        buffer.clear();
        for (int i : m) buffer.push_back(values.at<float>(i, c));
        auto mid = buffer.begin() + static_cast<std::ptrdiff_t>(buffer.size() / 2);
        std::nth_element(buffer.begin(), mid, buffer.end());
        sum[c].at<float>(gy, gx) = *mid;
      }
      weight[0].at<float>(gy, gx) = 1.f;
    }
  }
  const double sigma = options.smooth_cells;
  const int k = 2 * static_cast<int>(std::ceil(3 * sigma)) + 1;
  cv::Mat w;
  cv::GaussianBlur(weight[0], w, cv::Size(k, k), sigma, sigma, cv::BORDER_CONSTANT);
  std::vector<cv::Mat> dense(channels);
  for (int c = 0; c < channels; ++c) {
    cv::Mat v;
    cv::GaussianBlur(sum[c], v, cv::Size(k, k), sigma, sigma, cv::BORDER_CONSTANT);
    cv::Mat grid = v / cv::max(w, 1e-6f);
    // Cell centres lie at (g + 0.5) cell - 0.5 pixels, which is where resize puts them.
    cv::Mat full;
    cv::resize(grid, full, cv::Size(gw * cell, gh * cell), 0, 0, cv::INTER_LINEAR);
    dense[c] = full(cv::Rect(0, 0, size.width, size.height)).clone();
  }
  cv::Mat merged;
  cv::merge(dense, merged);
  cv::Mat distance;
  cv::distanceTransform(seeds, distance, cv::DIST_L2, cv::DIST_MASK_5);
  cv::Mat known = distance <= options.max_distance_px;
  merged.copyTo(out, known);
  return out;
}

}  // namespace matchloc
