// stage2/augment: geometric augmentations of a training pair (the paper's "vertical reflection"
// and "small additional rotation of the camera" for the second image). Each one amends images,
// depths, flow, camera and both poses together, so that the amended target pose still maps every
// pixel of a with its depth to where the amended flow says it goes in b.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <random>

#include "stage2/augment/pair_sample.h"

namespace matchloc::stage2 {

// The left-right mirror image of the pair: u -> (W - 1) - u in both images, depths and flow,
// cx -> (W - 1) - cx, p2 -> -p2, and both poses conjugated by S = diag(-1, 1, 1)
// (R' = S R S, t' = S t; derived in geometric.cc). Applied twice it gives the sample back.
void mirror(PairSample& sample);

struct RotationOptions {
  // The extra rotation of camera b: an axis uniform on the sphere and an angle uniform in
  // [0, max_degrees].
  double max_degrees = 3;

  // Throws InputError naming "rotation.max_degrees" unless it is within [0, 20].
  void validate() const;
};

Eigen::Matrix3d random_small_rotation(const RotationOptions& options, std::mt19937& rng);

// The largest crop centred on the image, of the image's aspect ratio and integer margins, whose
// every pixel p' of the image warped by `homography` (p' ~ H p) comes from inside the source
// image. Throws InputError when less than a tenth of each side would remain.
cv::Rect centred_valid_crop(const Eigen::Matrix3d& homography, const cv::Size& size);

// Rotates camera b about its centre by `extra` (x_b' = extra x_b): image_b and depth_b are
// warped by H = K extra K^-1 (depth z' = row 3 of extra times K^-1 p times z), both images,
// depths and the flow are cut to centred_valid_crop(H), cx and cy shift with the crop, the flow
// ends at H of its old end (unknown where that leaves the crop), and target and stage-1 both
// become (extra R, extra t). Needs an undistorted camera (InputError otherwise).
void rotate_second_camera(PairSample& sample, const Eigen::Matrix3d& extra);

// The same with a rotation drawn from `rng`; returns it.
Eigen::Matrix3d rotate_second_camera(PairSample& sample, const RotationOptions& options,
                                     std::mt19937& rng);

}  // namespace matchloc::stage2
