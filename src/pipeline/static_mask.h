#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace matchloc {

struct StaticMaskOptions {
  int max_samples = 24;  // frames sampled evenly over the sequence
};

// Detects image regions that do not change over the sequence (the vehicle's own body, a
// watermark) from sampled grayscale frames. Returns an 8-bit mask, 255 where features are
// allowed and 0 on static regions; all 255 when nothing static is found or fewer than 3 frames
// are given.
cv::Mat detect_static_mask(const std::vector<cv::Mat>& gray_frames,
                           const StaticMaskOptions& options = {});

}  // namespace matchloc
