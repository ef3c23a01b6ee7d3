// Nearest-neighbour matching of descriptor sets with Lowe's ratio test and the mutual check.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace matchloc {

struct DescriptorMatch {
  int a = 0, b = 0;  // rows of the two descriptor matrices
  // 1 - 0.5 (d1 / d2) / ratio: 0.5 at the ratio test's limit, 1 for a unique match.
  float confidence = 0.f;
};

struct DescriptorMatchOptions {
  float ratio = 0.8f;  // keep a when d1 < ratio * d2
  bool mutual = true;  // and, when set, when a is also the nearest neighbour of its match
};

// a, b: one descriptor per row, both CV_32F (L2 distance) or both CV_8U (Hamming distance).
// Throws std::invalid_argument for other or mismatched types and widths.
std::vector<DescriptorMatch> match_descriptors(const cv::Mat& a, const cv::Mat& b,
                                               const DescriptorMatchOptions& options);

}  // namespace matchloc
