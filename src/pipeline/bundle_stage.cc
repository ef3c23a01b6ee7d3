#include "pipeline/bundle_stage.h"

#include <algorithm>
#include <stdexcept>

#include "core/error.h"

namespace matchloc {
namespace {

constexpr const char* kModeNames[] = {"off", "window", "full"};  // in the order of the enum

void add_amended(PairReport& report, const std::string& stage) {
  if (std::find(report.amended_by.begin(), report.amended_by.end(), stage) ==
      report.amended_by.end())
    report.amended_by.push_back(stage);
}

}  // namespace

BundleMode parse_bundle_mode(const std::string& name) {
  for (int i = 0; i < 3; ++i)
    if (name == kModeNames[i]) return static_cast<BundleMode>(i);
  throw InputError("--ba", "unknown bundle adjustment '" + name + "' (known: off, window, full)");
}

std::string to_string(BundleMode mode) { return kModeNames[static_cast<int>(mode)]; }

void BundleOptions::validate() const {
  solver.validate();
  triangulation.validate();
  if (window_frames < 3) throw InputError("--ba-window", "the window holds at least 3 frames");
  if (sequence_max_iterations < 1)
    throw InputError("bundle.sequence_max_iterations", "must be at least 1");
  if (!(heuristic_rotation_sigma > 0) || !(heuristic_translation_sigma > 0) ||
      !(stationary_translation_sigma_m > 0) || !(weak_pair_rotation_sigma > 0))
    throw InputError("ba priors", "the priors' sigmas must be positive");
  if (weak_pair_inliers < 0) throw InputError("bundle.weak_pair_inliers", "must not be negative");
  if (mode != BundleMode::off && !bundle_adjustment_available())
    throw InputError("--ba",
                     "this build has no bundle adjustment: install Ceres "
                     "(scripts/install-deps.sh) and build again, or give --ba off");
}

BundleAdjustmentSummary adjust_pairs(const std::vector<PairReport*>& pairs,
                                     const std::vector<const std::vector<Match>*>& matches,
                                     const Camera& camera, const BundleOptions& options,
                                     std::size_t max_points, int max_iterations) {
  if (matches.size() != pairs.size())
    throw std::invalid_argument("adjust_pairs: one set of matches a pair");
  BundleProblem problem;
  problem.focal_px = 0.5 * (camera.fx + camera.fy);
  problem.camera_from_world.push_back(Pose::identity());
  std::vector<PairInliers> inliers;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const PairPose& pose = pairs[k]->pose;
    problem.camera_from_world.push_back(pose.pose * problem.camera_from_world.back());
    const std::optional<MeasuredGeometry>& geometry = pairs[k]->two_view.geometry;
    inliers.push_back({matches[k], geometry ? &geometry->inliers : nullptr});
    const double length = pose.pose.t.norm();
    switch (pose.path) {
      case PosePath::essential: {
        const double sigma_m =
            std::max(options.solver.length_sigma * length, options.solver.min_length_sigma_m);
        if (geometry && static_cast<int>(geometry->inliers.size()) < options.weak_pair_inliers)
          problem.relative_priors.push_back(
              {k, pose.pose, options.weak_pair_rotation_sigma, sigma_m});
        else
          problem.length_priors.push_back({k, length, sigma_m});
        break;
      }
      case PosePath::stationary:  // the points decide its rotation
        problem.relative_priors.push_back(
            {k, pose.pose, kPi, options.stationary_translation_sigma_m});
        break;
      case PosePath::no_overlap:
      case PosePath::degenerate:
        problem.relative_priors.push_back({k, pose.pose, options.heuristic_rotation_sigma,
                                           std::max(options.heuristic_translation_sigma * length,
                                                    options.solver.min_length_sigma_m)});
        break;
    }
  }
  problem.tracks = build_tracks(inliers, camera);
  triangulate_tracks(problem.tracks, problem.camera_from_world, problem.focal_px,
                     options.triangulation);
  BundleAdjustmentOptions solver = options.solver;
  solver.max_points = max_points;
  solver.max_iterations = max_iterations;
  const BundleAdjustmentSummary summary = adjust_bundle(problem, solver);
  if (!summary.usable) return summary;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    pairs[k]->pose.pose = problem.camera_from_world[k + 1] * problem.camera_from_world[k].inverse();
    add_amended(*pairs[k], "ba");
  }
  return summary;
}

BundleAdjustmentSummary adjust_sequence(std::vector<PairReport>& pairs,
                                        const std::vector<std::vector<Match>>& matches,
                                        const Camera& camera, const BundleOptions& options) {
  if (matches.size() != pairs.size())
    throw std::invalid_argument("adjust_sequence: one set of matches a pair");
  std::vector<PairReport*> reports;
  std::vector<const std::vector<Match>*> pair_matches;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    reports.push_back(&pairs[k]);
    pair_matches.push_back(&matches[k]);
  }
  return adjust_pairs(reports, pair_matches, camera, options,
                      options.solver.max_points * pairs.size() / (options.window_frames - 1),
                      options.sequence_max_iterations);
}

BundleStage::BundleStage(const BundleOptions& options) : options_(options) { options_.validate(); }

void BundleStage::process(FrameWindow& window, const Camera& camera) const {
  std::deque<WindowPair>& pairs = window.pairs();
  const std::size_t count = std::min(pairs.size(), options_.window_frames - 1);
  if (count < 2) return;  // one pair: its two-view estimate is already the best
  std::vector<PairReport*> reports;
  std::vector<const std::vector<Match>*> matches;
  for (std::size_t k = pairs.size() - count; k < pairs.size(); ++k) {
    reports.push_back(&pairs[k].report);
    matches.push_back(&pairs[k].matches);
  }
  pairs.back().report.bundle =
      adjust_pairs(reports, matches, camera, options_, options_.solver.max_points,
                   options_.solver.max_iterations);
}

}  // namespace matchloc
