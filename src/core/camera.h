#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

namespace matchloc {

// Pinhole camera with OpenCV's radial-tangential distortion (k1 k2 p1 p2 k3), intrinsics in
// pixels of the images as stored.
struct Camera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 5> dist{};  // k1 k2 p1 p2 k3
  int width = 0, height = 0;     // 0 when unknown (readers fill it from the first image)

  Eigen::Matrix3d K() const;
  bool has_distortion() const;
  // Throws InputError naming `source` when a value is NaN/inf, a focal length is not positive
  // or the principal point lies outside a known image size.
  void validate(const std::string& source) const;
};

}  // namespace matchloc
