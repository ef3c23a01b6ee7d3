#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

namespace matchloc {

// Where the camera sits on its vehicle: its height above the road and the unit normal of the
// road pointing down from the camera, in camera coordinates (+y for a level camera; another
// axis for one mounted on its side). It turns a triangulated road into metres (ba/).
struct CameraMount {
  double height_m = 0;
  Eigen::Vector3d down = Eigen::Vector3d::UnitY();
  // The rotation from the camera's frame to the frame its poses are reported in (a GPS/INS's,
  // whose ground truth the runs are compared with), as a rotation vector in radians: zero for
  // the camera's own. `matchloc calibrate` measures it; a run reports each relative pose as
  // C (R, t) C^T. A tilt of a fraction of a degree between two frames that a rig's extrinsic
  // calibrations put together turns every rotation's axis by as much (KITTI 07: 0.38 degrees).
  Eigen::Vector3d reference_from_camera = Eigen::Vector3d::Zero();
  // Throws InputError naming `source` unless the height is positive and finite, `down` is a
  // finite non-zero vector and the reference rotation is finite and under pi.
  void validate(const std::string& source) const;
};

// Pinhole camera with OpenCV's radial-tangential distortion (k1 k2 p1 p2 k3), intrinsics in
// pixels of the images as stored.
struct Camera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 5> dist{};      // k1 k2 p1 p2 k3
  int width = 0, height = 0;         // 0 when unknown (readers fill it from the first image)
  std::optional<CameraMount> mount;  // when known (camera.json "mount", --camera-height)

  Eigen::Matrix3d K() const;
  bool has_distortion() const;
  // Throws InputError naming `source` when a value is NaN/inf, a focal length is not positive
  // or the principal point lies outside a known image size, or the mount is invalid.
  void validate(const std::string& source) const;
};

}  // namespace matchloc
