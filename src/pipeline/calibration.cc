#include "pipeline/calibration.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/median.h"
#include "core/pose.h"

namespace matchloc {
namespace {

struct MeasuredPair {
  std::size_t from = 0, to = 0;
  std::vector<Match> matches;
  MeasuredGeometry geometry;
};

// truth^T C measured C^T as a rotation vector: zero where C explains the pair.
Eigen::Vector3d residual(const RotationPair& pair, const Eigen::Vector3d& w) {
  const Eigen::Matrix3d C = rotation_from_vector(w);
  return rotation_vector(pair.truth.transpose() * C * pair.measured * C.transpose());
}

double mean_error(const std::vector<RotationPair>& pairs, const Eigen::Vector3d& w) {
  double sum = 0;
  for (const RotationPair& pair : pairs) sum += residual(pair, w).norm();
  return pairs.empty() ? 0 : sum / static_cast<double>(pairs.size());
}

}  // namespace

Eigen::Vector3d fit_reference_rotation(const std::vector<RotationPair>& pairs) {
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  if (pairs.empty()) return w;
  constexpr double kStep = 1e-7;  // of the numeric Jacobian, radians
  for (int iteration = 0; iteration < 20; ++iteration) {
    std::vector<Eigen::Vector3d> r;
    std::vector<double> norms;
    for (const RotationPair& pair : pairs) {
      r.push_back(residual(pair, w));
      norms.push_back(r.back().norm());
    }
    const double scale = std::max(1.4826 * median_of(norms), 1e-9);
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      Eigen::Matrix3d J;
      for (int j = 0; j < 3; ++j)
        J.col(j) = (residual(pairs[k], w + kStep * Eigen::Vector3d::Unit(j)) - r[k]) / kStep;
      const double weight = 1 / (1 + (norms[k] / scale) * (norms[k] / scale));
      H += weight * J.transpose() * J;
      g += weight * J.transpose() * r[k];
    }
    // A small damping keeps the direction a pure yaw leaves free where it is.
    H += 1e-6 * H.trace() * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d step = -H.ldlt().solve(g);
    if (!step.allFinite()) break;
    w += step;
    if (step.norm() < 1e-10) break;
  }
  return w;
}

void MountCalibrationOptions::validate() const {
  odometry.validate();
  ground.validate();
  if (!(down.norm() > 0)) throw InputError("--down", "the road's down direction must be non-zero");
  if (min_pairs < 1) throw InputError("calibration.min_pairs", "must be at least 1");
}

MountCalibration calibrate_mount(const io::Sequence& sequence, const Matcher& matcher,
                                 const MountCalibrationOptions& options) {
  options.validate();
  if (!sequence.ground_truth)
    throw InputError(sequence.source, "calibrating the mount needs the sequence's ground truth");
  std::vector<MeasuredPair> measured;
  OdometryOptions odometry = options.odometry;
  odometry.on_pair_measured = [&](const WindowFrame& from, const WindowFrame& to,
                                  const WindowPair& pair) {
    const std::optional<MeasuredGeometry>& geometry = pair.report.two_view.geometry;
    if (geometry && geometry->model == GeometryModel::essential)
      measured.push_back({from.index, to.index, pair.matches, *geometry});
  };
  run_odometry(sequence, matcher, odometry);

  MountCalibration result;
  result.pairs = measured.size();
  // A unit height: each plane's scale is then 1 / its distance in baseline units.
  GroundPlaneOptions held = options.ground;
  held.fit_normal = false;  // as the scale stage fits it
  result.mount.down = options.down.normalized();
  if (options.ground.normal_from_travel) {  // over the whole sequence, not a window
    std::vector<Eigen::Vector3d> travel;
    for (const MeasuredPair& pair : measured) travel.push_back(travel_direction(pair.geometry));
    result.mount.down =
        level_with_travel(travel, result.mount.down, options.ground.max_normal_deviation_deg);
  }
  const CameraMount calibrated{1.0, result.mount.down};
  const std::vector<Pose>& truth = *sequence.ground_truth;
  std::vector<double> heights;
  for (const MeasuredPair& pair : measured) {
    const auto fit =
        fit_ground_plane(pair.matches, pair.geometry, sequence.camera, calibrated, held);
    if (!fit || !fit->confident || !(fit->scale > 0)) continue;
    const double baseline = (truth.at(pair.to).t - truth.at(pair.from).t).norm();
    if (!(baseline > 0)) continue;
    heights.push_back(baseline / fit->scale);
  }
  result.height_pairs = heights.size();
  if (heights.size() < options.min_pairs) {
    throw InputError(sequence.source, "only " + std::to_string(heights.size()) + " of " +
                                          std::to_string(result.pairs) +
                                          " pairs see the road confidently; calibrating needs " +
                                          std::to_string(options.min_pairs) +
                                          " (is --down right?)");
  }
  result.mount.height_m = median_of(heights);
  std::vector<double> deviations;
  for (const double h : heights) deviations.push_back(std::abs(h - result.mount.height_m));
  result.height_spread = 1.4826 * median_of(deviations) / result.mount.height_m;

  std::vector<RotationPair> rotations;
  for (const MeasuredPair& pair : measured)
    rotations.push_back({pair.geometry.R, (truth.at(pair.to).inverse() * truth.at(pair.from)).R});
  result.mount.reference_from_camera = fit_reference_rotation(rotations);
  result.rotation_error_before = mean_error(rotations, Eigen::Vector3d::Zero());
  result.rotation_error_after = mean_error(rotations, result.mount.reference_from_camera);
  return result;
}

}  // namespace matchloc
