// Keeping a spatially even subset of keypoints: detectors rank by response, which piles the
// keypoints onto the most textured objects and leaves the rest of the image, often the part a
// turning camera keeps in view, without any.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace matchloc {

// At most `count` keypoints, taken round by round from square cells of `cell_px` pixels: every
// cell's strongest, then every cell's second strongest, ... (strongest first within a round).
std::vector<cv::KeyPoint> spread_keypoints(const std::vector<cv::KeyPoint>& keypoints, int count,
                                           int cell_px);

}  // namespace matchloc
