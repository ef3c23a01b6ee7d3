// eval: relative-pose accuracy of two-view estimates in the protocol of SuperGlue and LoFTR
// (github.com/magicleap/SuperGluePretrainedNetwork utils.py: compute_pose_error, pose_auc), so
// that matchers can be compared with their published figures.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/pose.h"

namespace matchloc::eval {

// Errors of an estimated relative pose, in degrees.
struct RelativePoseError {
  double rotation_deg = 0;     // angle of R_estimate^T R_truth
  double translation_deg = 0;  // angle between the translation directions, folded as below
  // The protocol's pose error: max(rotation, translation).
  double max_deg() const;
};

// The error of the estimate (R, t) of second_from_first against the truth. As in SuperGlue, the
// translation angle e becomes min(e, 180 - e): an essential matrix defines t only up to sign.
// A truth without translation has no direction and scores 0 (LoFTR's ignore_gt_t_thr); an
// estimate without one scores 180 degrees. Throws std::invalid_argument for non-finite input.
RelativePoseError relative_pose_error(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                      const Pose& truth);

// SuperGlue's pose_auc: the recall curve of the sorted errors, starting at (0, 0), integrated by
// trapezoids up to each threshold and divided by it, so 1 means every error is 0 and an error at
// or above the threshold adds nothing. Failures count as +infinity. One area per threshold, in
// [0, 1]. Throws std::invalid_argument for no errors, a NaN or negative error, or a threshold
// that is not positive and finite.
std::vector<double> pose_auc(std::vector<double> errors, const std::vector<double>& thresholds);

}  // namespace matchloc::eval
