// The bundle adjustment on Ceres, built into libmatchloc_bundle.so (bundle_module.h).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ba/bundle_costs.h"
#include "ba/bundle_module.h"

namespace matchloc {
namespace {

// A pose as Ceres sees it: the quaternion's coefficients (x, y, z, w) and the translation.
struct PoseBlock {
  double q[4];
  double t[3];
};

PoseBlock to_block(const Pose& pose) {
  const Eigen::Quaterniond q = pose.quaternion();
  return {{q.x(), q.y(), q.z(), q.w()}, {pose.t.x(), pose.t.y(), pose.t.z()}};
}

Pose from_block(const PoseBlock& block) {
  const Eigen::Quaterniond q(block.q[3], block.q[0], block.q[1], block.q[2]);
  return Pose::from_quaternion(q.normalized(), Eigen::Vector3d(block.t));
}

// The tracks that take part: triangulated, the longest first, then the best reprojected.
std::vector<std::size_t> chosen_tracks(const std::vector<Track>& tracks, std::size_t limit) {
  std::vector<std::size_t> chosen;
  for (std::size_t i = 0; i < tracks.size(); ++i)
    if (tracks[i].triangulated) chosen.push_back(i);
  std::stable_sort(chosen.begin(), chosen.end(), [&](std::size_t a, std::size_t b) {
    const std::size_t na = tracks[a].observations.size(), nb = tracks[b].observations.size();
    if (na != nb) return na > nb;
    return tracks[a].max_reprojection_px < tracks[b].max_reprojection_px;
  });
  if (chosen.size() > limit) chosen.resize(limit);
  return chosen;
}

double rms_px(const std::vector<Track>& tracks, const std::vector<std::size_t>& chosen,
              const std::vector<Pose>& camera_from_world, double focal_px) {
  double sum = 0;
  std::size_t n = 0;
  for (const std::size_t i : chosen) {
    for (const TrackObservation& obs : tracks[i].observations) {
      const Eigen::Vector3d p = camera_from_world[obs.frame] * tracks[i].point;
      sum += (focal_px * (p.hnormalized() - obs.normalised)).squaredNorm();
      ++n;
    }
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : 0;
}

BundleAdjustmentSummary adjust_with_ceres(BundleProblem& problem,
                                          const BundleAdjustmentOptions& options) {
  const std::size_t frames = problem.camera_from_world.size();
  BundleAdjustmentSummary summary;
  const std::vector<std::size_t> chosen = chosen_tracks(problem.tracks, options.max_points);
  summary.points = chosen.size();
  summary.initial_rms_px =
      rms_px(problem.tracks, chosen, problem.camera_from_world, problem.focal_px);
  summary.final_rms_px = summary.initial_rms_px;
  if (frames < 2 || chosen.empty()) return summary;

  std::vector<PoseBlock> poses;
  for (const Pose& pose : problem.camera_from_world) poses.push_back(to_block(pose));
  std::vector<Eigen::Vector3d> points;
  for (const std::size_t i : chosen) points.push_back(problem.tracks[i].point);

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  ceres::EigenQuaternionManifold quaternion;
  for (PoseBlock& pose : poses) {
    ceres_problem.AddParameterBlock(pose.q, 4, &quaternion);
    ceres_problem.AddParameterBlock(pose.t, 3);
  }
  ceres::CauchyLoss loss(options.loss_px);
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    for (const TrackObservation& obs : problem.tracks[chosen[k]].observations) {
      PoseBlock& pose = poses[obs.frame];
      ceres_problem.AddResidualBlock(
          ba_costs::Reprojection::create(obs.normalised, problem.focal_px), &loss, pose.q, pose.t,
          points[k].data());
      ++summary.observations;
    }
  }
  for (const RelativePosePrior& prior : problem.relative_priors) {
    PoseBlock &a = poses[prior.from], &b = poses[prior.from + 1];
    ceres_problem.AddResidualBlock(
        ba_costs::RelativePose::create(prior.b_from_a, prior.rotation_sigma,
                                       prior.translation_sigma_m),
        nullptr, a.q, a.t, b.q, b.t);
  }
  for (const LengthPrior& prior : problem.length_priors) {
    PoseBlock &a = poses[prior.from], &b = poses[prior.from + 1];
    ceres_problem.AddResidualBlock(ba_costs::Length::create(prior.length_m, prior.sigma_m), nullptr,
                                   a.q, a.t, b.q, b.t);
  }
  ceres_problem.SetParameterBlockConstant(poses[0].q);
  ceres_problem.SetParameterBlockConstant(poses[0].t);

  ceres::Solver::Options solver_options;
  // A window's reduced camera system is small and dense; a whole sequence's (--ba full) is
  // banded, as only nearby frames share points.
  constexpr std::size_t kSparseFrom = 64;
  solver_options.linear_solver_type =
      frames >= kSparseFrom && ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)
          ? ceres::SPARSE_SCHUR
          : ceres::DENSE_SCHUR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = options.threads;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary solved;
  ceres::Solve(solver_options, &ceres_problem, &solved);
  summary.iterations = static_cast<int>(solved.iterations.size());
  summary.usable = solved.IsSolutionUsable() && solved.final_cost <= solved.initial_cost;
  if (!summary.usable) return summary;
  for (std::size_t f = 0; f < frames; ++f) problem.camera_from_world[f] = from_block(poses[f]);
  for (std::size_t k = 0; k < chosen.size(); ++k) problem.tracks[chosen[k]].point = points[k];
  summary.final_rms_px =
      rms_px(problem.tracks, chosen, problem.camera_from_world, problem.focal_px);
  return summary;
}

}  // namespace
}  // namespace matchloc

extern "C" __attribute__((visibility("default"))) const matchloc::bundle_module::Entry*
matchloc_bundle_entry() {
  static const matchloc::bundle_module::Entry entry{
      matchloc::bundle_module::kAbiVersion, sizeof(matchloc::BundleProblem),
      sizeof(matchloc::BundleAdjustmentOptions), &matchloc::adjust_with_ceres};
  return &entry;
}
