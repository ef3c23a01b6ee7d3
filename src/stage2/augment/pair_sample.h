// stage2/augment: one training pair of the learned refiner (the paper's second stage), the unit
// that every augmentation amends as a whole so that images, depths, flow and poses stay
// consistent with each other.
#pragma once

#include <cmath>
#include <opencv2/core.hpp>
#include <string>

#include "core/camera.h"
#include "core/pose.h"

namespace matchloc::stage2 {

struct PairSample {
  cv::Mat image_a, image_b;  // CV_8UC1 or CV_8UC3 (BGR), both of the camera's size and type
  cv::Mat depth_a, depth_b;  // CV_32F camera z (metres or relative), 0 where unknown (sky)
  cv::Mat flow;              // CV_32FC2, a -> b in pixels at each pixel of a; NaN where unknown
  Camera camera;             // intrinsics of both images, width/height = the images' size
  double dt = 0;             // seconds from a to b
  Pose target;               // ground-truth b_from_a (x_b = R x_a + t), what the refiner learns
  Pose stage1;               // stage-1 estimate of b_from_a, the refiner's input
};

// Flow is known where both components are finite (unknown flow is NaN).
inline bool flow_known(const cv::Vec2f& flow) {
  return std::isfinite(flow[0]) && std::isfinite(flow[1]);
}

// Throws InputError naming `where` and the field when the Mats' types or sizes disagree with
// each other or with the camera, or the camera itself is invalid.
void validate(const PairSample& sample, const std::string& where);

// The sample at another size: images by area (linear when enlarging), depths and flow nearest
// (no mixing of known and unknown values), flow vectors and intrinsics scaled with the axes
// (pixel centres: u' + 0.5 = s (u + 0.5)). The same sample at its own size.
PairSample resize_sample(const PairSample& sample, const cv::Size& size);

}  // namespace matchloc::stage2
