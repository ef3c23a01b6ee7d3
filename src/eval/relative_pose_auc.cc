#include "eval/relative_pose_auc.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace matchloc::eval {
namespace {

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

// Angle between two non-zero vectors, from atan2 of the cross and dot products: exact near 0
// and 180 degrees, where acos of the normalised dot product loses half the digits.
double angle_between_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return kDegreesPerRadian * std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

double RelativePoseError::max_deg() const { return std::max(rotation_deg, translation_deg); }

RelativePoseError relative_pose_error(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                      const Pose& truth) {
  if (!R.allFinite() || !t.allFinite() || !truth.all_finite())
    throw std::invalid_argument("relative_pose_error: the poses must be finite");
  RelativePoseError error;
  error.rotation_deg = kDegreesPerRadian * rotation_angle(R.transpose() * truth.R);
  if (truth.t.norm() == 0) {
    error.translation_deg = 0;
  } else if (t.norm() == 0) {
    error.translation_deg = 180;
  } else {
    const double angle = angle_between_deg(t, truth.t);
    error.translation_deg = std::min(angle, 180 - angle);
  }
  return error;
}

std::vector<double> pose_auc(std::vector<double> errors, const std::vector<double>& thresholds) {
  if (errors.empty()) throw std::invalid_argument("pose_auc: no errors");
  for (const double e : errors)
    if (!(e >= 0)) throw std::invalid_argument("pose_auc: errors must be >= 0 (inf: a failure)");
  std::sort(errors.begin(), errors.end());
  const double n = static_cast<double>(errors.size());
  std::vector<double> areas;
  for (const double threshold : thresholds) {
    if (!(threshold > 0 && std::isfinite(threshold)))
      throw std::invalid_argument("pose_auc: thresholds must be positive and finite");
    // The curve through (0, 0) and (errors[i], (i + 1) / n) for the errors below the threshold
    // (np.searchsorted, side left), closed by a flat piece to the threshold.
    double area = 0, previous_error = 0, previous_recall = 0;
    std::size_t i = 0;
    for (; i < errors.size() && errors[i] < threshold; ++i) {
      const double recall = static_cast<double>(i + 1) / n;
      area += 0.5 * (previous_recall + recall) * (errors[i] - previous_error);
      previous_error = errors[i];
      previous_recall = recall;
    }
    area += previous_recall * (threshold - previous_error);
    areas.push_back(area / threshold);
  }
  return areas;
}

}  // namespace matchloc::eval
