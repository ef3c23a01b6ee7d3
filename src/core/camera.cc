#include "core/camera.h"

#include <cmath>

#include "core/error.h"
#include "core/pose.h"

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
    if (!std::isfinite(d))
      throw InputError(source, "distortion coefficients contain NaN or infinity");
  }
  if (fx <= 0 || fy <= 0) throw InputError(source, "focal length must be positive");
  if (width > 0 && height > 0 && (cx < 0 || cx > width || cy < 0 || cy > height)) {
    throw InputError(source, "principal point lies outside the image");
  }
  if (mount) mount->validate(source);
}

void CameraMount::validate(const std::string& source) const {
  if (!(height_m > 0 && std::isfinite(height_m)))
    throw InputError(source, "the camera's mount height must be a positive number of metres");
  if (!down.allFinite() || !(down.norm() > 0))
    throw InputError(source, "the mount's down vector must be finite and non-zero");
  if (!reference_from_camera.allFinite() || !(reference_from_camera.norm() < kPi))
    throw InputError(source, "the mount's reference rotation must be finite and under 180 degrees");
}

}  // namespace matchloc
