// pipeline: the camera's height calibrated from a sequence with ground truth (`matchloc
// calibrate`): the road's normal levelled with the directions of travel, then the median over the
// ground planes that stage 1's pairs see confidently of each plane's distance in baseline units
// times the pair's true baseline length. What the metric scale (--scale-source ground|auto) then
// uses; a bias of the plane fit is taken in with it.
#pragma once

#include <cstddef>

#include "ba/ground_plane.h"
#include "core/camera.h"
#include "io/sequence.h"
#include "matching/matcher.h"
#include "pipeline/odometry.h"

namespace matchloc {

struct MountCalibrationOptions {
  OdometryOptions odometry;  // stage 1 (its scale is not used)
  // The planes are held at the road's normal: `down` (camera.json's mount, else +y; --down),
  // levelled with the sequence's directions of travel where ground.normal_from_travel (as the
  // scale stage levels it over the pairs so far), and that normal is written with the height. It is
  // not fitted freely per pair: such a normal tilts towards the far points, whose depths are the
  // least certain (1.4 degrees on a synthetic street, which put the height 30 % high).
  GroundPlaneOptions ground;
  Eigen::Vector3d down = Eigen::Vector3d::UnitY();
  std::size_t min_pairs = 3;  // confident ground planes needed for a calibration
  void validate() const;
};

struct MountCalibration {
  CameraMount mount;
  std::size_t pairs = 0;         // measured pairs of the sequence
  std::size_t height_pairs = 0;  // confident planes under the calibrated normal
  double height_spread = 0;      // 1.4826 MAD of the pairs' heights, relative to the median
};

// Throws InputError when the sequence has no ground truth or fewer than min_pairs confident
// ground planes (naming the sequence).
MountCalibration calibrate_mount(const io::Sequence& sequence, const Matcher& matcher,
                                 const MountCalibrationOptions& options = {});

}  // namespace matchloc
