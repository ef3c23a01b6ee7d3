// pipeline: the camera's mount calibrated from a sequence with ground truth (`matchloc
// calibrate`): the road's normal levelled with the directions of travel, then the median over the
// ground planes that stage 1's pairs see confidently of each plane's distance in baseline units
// times the pair's true baseline length. What the metric scale (--scale-source ground|auto) then
// uses; a bias of the plane fit is taken in with it. And the rotation between the camera's frame
// and the ground truth's, in which runs then report their poses.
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
  // The pairs' mean rotation error (radians) against the ground truth in the camera's frame,
  // and in the reference frame that mount.reference_from_camera turns them into.
  double rotation_error_before = 0, rotation_error_after = 0;
};

// One pair's relative rotation as measured in the camera's frame and as the ground truth gives
// it in its own (b_from_a both).
struct RotationPair {
  Eigen::Matrix3d measured, truth;
};

// The rotation C (a rotation vector, radians) from the camera's frame to the ground truth's
// that best explains the measured rotations, truth = C measured C^T: Gauss-Newton under a Cauchy
// loss (its scale 1.4826 times the residuals' median), so that a few wrong pairs do not pull it.
// Only pairs that rotate tell of C: about the axis they turn about it stays undetermined (a car's
// yaw leaves C's component about the vertical free) and comes out near zero. Zero for no pairs.
Eigen::Vector3d fit_reference_rotation(const std::vector<RotationPair>& pairs);

// Throws InputError when the sequence has no ground truth or fewer than min_pairs confident
// ground planes (naming the sequence).
MountCalibration calibrate_mount(const io::Sequence& sequence, const Matcher& matcher,
                                 const MountCalibrationOptions& options = {});

}  // namespace matchloc
