// eval: trajectory metrics computed exactly as evo (github.com/MichaelGrupp/evo) computes them,
// so that numbers can be compared with published evo results, and the AISG-SLA challenge metric.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/pose.h"

namespace matchloc::eval {

// evo's rotation angle in radians: the norm of SciPy 1.10.1's Rotation.from_matrix(R).as_rotvec(),
// i.e. Markley's quaternion extraction applied to R as stored. For the slightly non-orthonormal
// matrices of KITTI files this differs from acos((tr R - 1) / 2) by up to 0.04 degrees.
double rotation_angle_evo(const Eigen::Matrix3d& R);

// What one error measures.
enum class PoseRelation { translation_part, rotation_angle_deg, full_transformation };
PoseRelation parse_pose_relation(const std::string& name);  // evo's names; throws InputError

// APE: one error per pose of `estimate` (already associated with and aligned to `reference`).
// translation_part is the distance of the positions; otherwise E_i = inv(P_i) Q_i and the error is
// its angle in degrees or ||E_i - I||_F.
std::vector<double> ape_errors(const std::vector<Pose>& reference,
                               const std::vector<Pose>& estimate, PoseRelation relation);

enum class DeltaUnit { frames, metres };
DeltaUnit parse_delta_unit(const std::string& name);  // "frames" or "m"; throws InputError
std::string to_string(DeltaUnit unit);                // "frames" or "m"

struct RpeOptions {
  double delta = 1;  // a whole number of frames, or metres of path length
  DeltaUnit unit = DeltaUnit::frames;
  bool all_pairs = false;      // every start index, not just consecutive steps of delta
  double rel_delta_tol = 0.1;  // metres with all_pairs: accepted |path - delta| / delta

  void validate() const;  // throws InputError for a non-positive or fractional frame delta
};

using IndexPair = std::pair<std::size_t, std::size_t>;

// evo's choice of index pairs (i, j) on `poses` (the estimate, after any alignment): in frames
// (0, d), (d, 2d), ... or all (i, i + d); in metres, consecutive indices where the path length
// walked since the last one reaches delta (index 0 does not start a pair), or for all_pairs the
// j > i whose path length from i is closest to delta, if within the tolerance.
std::vector<IndexPair> rpe_pairs(const std::vector<Pose>& poses, const RpeOptions& options);

// RPE: E = inv(inv(Q_i) Q_j) inv(P_i) P_j per pair; translation_part = ||t(E)||.
std::vector<double> rpe_errors(const std::vector<Pose>& reference,
                               const std::vector<Pose>& estimate,
                               const std::vector<IndexPair>& pairs, PoseRelation relation);

// The AISG-SLA challenge metric over adjacent poses i, i+1 of one trajectory (world_from_camera,
// ground truth P and prediction P_hat already matched pose by pose):
// E = inv(inv(P_hat_j) P_hat_i) (inv(P_j) P_i), rotation = mean acos(clamp((tr R_E - 1) / 2)),
// translation = mean ||t_E||.
struct ChallengeErrors {
  double rotation_rad = 0;
  double translation_m = 0;
  std::size_t pairs = 0;
};
// Throws std::invalid_argument for fewer than two poses or different lengths.
ChallengeErrors challenge_errors(const std::vector<Pose>& ground_truth,
                                 const std::vector<Pose>& prediction);

}  // namespace matchloc::eval
