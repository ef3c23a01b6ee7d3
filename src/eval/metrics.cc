#include "eval/metrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "core/error.h"

namespace matchloc::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;

void require_same_length(const std::vector<Pose>& reference, const std::vector<Pose>& estimate) {
  if (reference.size() != estimate.size()) {
    throw std::invalid_argument("trajectory metrics need associated trajectories of equal length");
  }
}

double error_of(const Pose& E, PoseRelation relation) {
  switch (relation) {
    case PoseRelation::translation_part:
      return E.t.norm();
    case PoseRelation::rotation_angle_deg:
      return rotation_angle_evo(E.R) * (180.0 / kPi);  // numpy's rad2deg
    case PoseRelation::full_transformation:
      return (E.matrix() - Eigen::Matrix4d::Identity()).norm();
  }
  return 0;
}

// Cumulative path length D_k = sum of ||p_m - p_{m-1}|| for m <= k, summed in order like
// numpy.cumsum.
std::vector<double> path_lengths(const std::vector<Pose>& poses) {
  std::vector<double> lengths(poses.size(), 0.0);
  for (std::size_t k = 1; k < poses.size(); ++k) {
    lengths[k] = lengths[k - 1] + (poses[k - 1].t - poses[k].t).norm();
  }
  return lengths;
}

std::vector<IndexPair> pairs_by_frames(std::size_t n, std::size_t delta, bool all_pairs) {
  std::vector<IndexPair> pairs;
  const std::size_t step = all_pairs ? 1 : delta;
  for (std::size_t i = 0; i + delta < n; i += step) pairs.emplace_back(i, i + delta);
  return pairs;
}

std::vector<IndexPair> consecutive_pairs_by_path(const std::vector<Pose>& poses, double delta) {
  std::vector<std::size_t> ends;
  double walked = 0;
  for (std::size_t k = 1; k < poses.size(); ++k) {
    walked += (poses[k].t - poses[k - 1].t).norm();
    if (walked >= delta) {
      ends.push_back(k);
      walked = 0;
    }
  }
  std::vector<IndexPair> pairs;
  for (std::size_t k = 1; k < ends.size(); ++k) pairs.emplace_back(ends[k - 1], ends[k]);
  return pairs;
}

std::vector<IndexPair> all_pairs_by_path(const std::vector<Pose>& poses, double delta,
                                         double rel_tol) {
  const std::vector<double> lengths = path_lengths(poses);
  std::vector<IndexPair> pairs;
  for (std::size_t i = 0; i + 1 < lengths.size(); ++i) {
    // First argmin over j > i of |(D_j - D_i) - delta|. D is non-decreasing, so the error falls
    // until D_j - D_i reaches delta and rises after: the search can stop there.
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_j = i + 1;
    for (std::size_t j = i + 1; j < lengths.size(); ++j) {
      const double miss = (lengths[j] - lengths[i]) - delta;
      if (std::abs(miss) < best) {
        best = std::abs(miss);
        best_j = j;
      }
      if (miss >= 0) break;
    }
    if (best <= rel_tol * delta) pairs.emplace_back(i, best_j);
  }
  return pairs;
}

}  // namespace

double rotation_angle_evo(const Eigen::Matrix3d& R) {
  const double trace = R(0, 0) + R(1, 1) + R(2, 2);
  const std::array<double, 4> decision = {R(0, 0), R(1, 1), R(2, 2), trace};
  const auto largest = std::max_element(decision.begin(), decision.end()) - decision.begin();
  Eigen::Vector4d q;  // x, y, z, w
  if (largest == 3) {
    q << R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1), 1 + trace;
  } else {
    const int i = static_cast<int>(largest), j = (i + 1) % 3, k = (j + 1) % 3;
    q(i) = 1 - trace + 2 * R(i, i);
    q(j) = R(j, i) + R(i, j);
    q(k) = R(k, i) + R(i, k);
    q(3) = R(k, j) - R(j, k);
  }
  q /= q.norm();
  if (q(3) < 0) q = -q;
  return 2 * std::atan2(q.head<3>().norm(), q(3));
}

PoseRelation parse_pose_relation(const std::string& name) {
  if (name == "translation_part") return PoseRelation::translation_part;
  if (name == "rotation_angle_deg") return PoseRelation::rotation_angle_deg;
  if (name == "full_transformation") return PoseRelation::full_transformation;
  throw InputError("", "unknown pose relation '" + name +
                           "' (known: translation_part, rotation_angle_deg, full_transformation)");
}

std::vector<double> ape_errors(const std::vector<Pose>& reference,
                               const std::vector<Pose>& estimate, PoseRelation relation) {
  require_same_length(reference, estimate);
  std::vector<double> errors;
  errors.reserve(estimate.size());
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    // evo takes the translation error from the positions, not from inv(P) Q.
    errors.push_back(relation == PoseRelation::translation_part
                         ? (estimate[i].t - reference[i].t).norm()
                         : error_of(estimate[i].inverse() * reference[i], relation));
  }
  return errors;
}

DeltaUnit parse_delta_unit(const std::string& name) {
  if (name == "frames") return DeltaUnit::frames;
  if (name == "m") return DeltaUnit::metres;
  throw InputError("", "unknown RPE delta unit '" + name + "' (known: frames, m)");
}

std::string to_string(DeltaUnit unit) { return unit == DeltaUnit::frames ? "frames" : "m"; }

void RpeOptions::validate() const {
  if (!(delta > 0) || !std::isfinite(delta)) {
    throw InputError("", "the RPE delta must be positive, got " + std::to_string(delta));
  }
  if (unit == DeltaUnit::frames && delta != std::floor(delta)) {
    throw InputError("",
                     "an RPE delta in frames must be a whole number, got " + std::to_string(delta));
  }
  if (!(rel_delta_tol >= 0)) throw InputError("", "the RPE delta tolerance must not be negative");
}

std::vector<IndexPair> rpe_pairs(const std::vector<Pose>& poses, const RpeOptions& options) {
  options.validate();
  if (options.unit == DeltaUnit::frames) {
    return pairs_by_frames(poses.size(), static_cast<std::size_t>(options.delta),
                           options.all_pairs);
  }
  return options.all_pairs ? all_pairs_by_path(poses, options.delta, options.rel_delta_tol)
                           : consecutive_pairs_by_path(poses, options.delta);
}

std::vector<double> rpe_errors(const std::vector<Pose>& reference,
                               const std::vector<Pose>& estimate,
                               const std::vector<IndexPair>& pairs, PoseRelation relation) {
  require_same_length(reference, estimate);
  std::vector<double> errors;
  errors.reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    const Pose reference_motion = reference.at(i).inverse() * reference.at(j);
    const Pose estimate_motion = estimate.at(i).inverse() * estimate.at(j);
    errors.push_back(error_of(reference_motion.inverse() * estimate_motion, relation));
  }
  return errors;
}

ChallengeErrors challenge_errors(const std::vector<Pose>& ground_truth,
                                 const std::vector<Pose>& prediction) {
  require_same_length(ground_truth, prediction);
  if (prediction.size() < 2) throw std::invalid_argument("the challenge metric needs two poses");
  ChallengeErrors result;
  for (std::size_t i = 0, j = 1; j < prediction.size(); ++i, ++j) {
    const Pose predicted_motion = prediction[j].inverse() * prediction[i];
    const Pose true_motion = ground_truth[j].inverse() * ground_truth[i];
    const Pose E = predicted_motion.inverse() * true_motion;
    const double cosine = std::clamp((E.R.trace() - 1) / 2, -1.0, 1.0);
    result.rotation_rad += std::acos(cosine);
    result.translation_m += E.t.norm();
    ++result.pairs;
  }
  result.rotation_rad /= static_cast<double>(result.pairs);
  result.translation_m /= static_cast<double>(result.pairs);
  return result;
}

}  // namespace matchloc::eval
