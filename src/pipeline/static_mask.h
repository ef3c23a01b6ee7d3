#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace matchloc {

struct StaticMaskOptions {
  int max_samples = 24;          // frames sampled evenly over the sequence
  int working_width = 320;       // frames are analysed at most this wide
  int window = 7;                // correlation patch, pixels at the working size
  double min_contrast = 2.5;     // grey-level deviation of a patch that counts as texture
  double min_correlation = 0.7;  // NCC of a patch with itself in another frame: "unchanged"
  // A neighbourhood is static when this share of its textured patches is unchanged over the
  // frame pairs, and textured in at least min_evidence of the pairs.
  double min_static_share = 0.6;
  double min_evidence = 0.05;
  double min_area = 0.005;  // of the image; smaller static specks are ignored
  // More than this share of the image static means the camera stood still over the samples:
  // body and scene cannot be told apart, so nothing is masked.
  double max_area = 0.5;
  bool require_border_contact = true;  // a vehicle body or an overlay reaches the image border
  double margin = 0.006;  // of the image width, masked around static regions (descriptors there
                          // would straddle their outline)
};

// Detects image regions that do not change over the sequence (the vehicle's own body, a
// watermark) from sampled grayscale frames, robustly to exposure and gamma changes. Returns an
// 8-bit mask, 255 where features are allowed and 0 on static regions; all 255 when nothing static
// is found or fewer than 3 frames are given, and an empty Mat for no frames. Throws InputError
// when the frames are not all 8-bit grayscale of one size.
cv::Mat detect_static_mask(const std::vector<cv::Mat>& gray_frames,
                           const StaticMaskOptions& options = {});

}  // namespace matchloc
