#include "core/camera.h"

#include <cmath>

#include "core/error.h"

namespace matchloc {

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

bool Camera::has_distortion() const {
  for (double d : dist) {
    if (d != 0.0) return true;
  }
  return false;
}

void Camera::validate(const std::string& source) const {
  for (double v : {fx, fy, cx, cy}) {
    if (!std::isfinite(v)) throw InputError(source, "camera intrinsics contain NaN or infinity");
  }
  for (double d : dist) {
    if (!std::isfinite(d)) throw InputError(source, "distortion coefficients contain NaN or infinity");
  }
  if (fx <= 0 || fy <= 0) throw InputError(source, "focal length must be positive");
  if (width > 0 && height > 0 && (cx < 0 || cx > width || cy < 0 || cy > height)) {
    throw InputError(source, "principal point lies outside the image");
  }
}

}  // namespace matchloc
