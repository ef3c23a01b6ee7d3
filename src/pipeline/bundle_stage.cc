#include "pipeline/bundle_stage.h"

#include <algorithm>

#include "core/error.h"

namespace matchloc {
namespace {

constexpr const char* kModeNames[] = {"off", "window"};  // in the order of the enum

void add_amended(PairReport& report, const std::string& stage) {
  if (std::find(report.amended_by.begin(), report.amended_by.end(), stage) ==
      report.amended_by.end())
    report.amended_by.push_back(stage);
}

}  // namespace

BundleMode parse_bundle_mode(const std::string& name) {
  for (int i = 0; i < 2; ++i)
    if (name == kModeNames[i]) return static_cast<BundleMode>(i);
  throw InputError("--ba", "unknown bundle adjustment '" + name + "' (known: off, window)");
}

std::string to_string(BundleMode mode) { return kModeNames[static_cast<int>(mode)]; }

void BundleOptions::validate() const {
  solver.validate();
  triangulation.validate();
  if (window_frames < 3) throw InputError("--ba-window", "the window holds at least 3 frames");
  if (!(heuristic_rotation_sigma > 0) || !(heuristic_translation_sigma > 0) ||
      !(stationary_translation_sigma_m > 0))
    throw InputError("ba priors", "the priors' sigmas must be positive");
  if (mode != BundleMode::off && !bundle_adjustment_available())
    throw InputError("--ba",
                     "this build has no bundle adjustment: install Ceres "
                     "(scripts/install-deps.sh) and build again, or give --ba off");
}

BundleStage::BundleStage(const BundleOptions& options) : options_(options) { options_.validate(); }

void BundleStage::process(FrameWindow& window, const Camera& camera) const {
  std::deque<WindowPair>& pairs = window.pairs();
  const std::size_t count = std::min(pairs.size(), options_.window_frames - 1);
  if (count < 2) return;  // one pair: its two-view estimate is already the best
  const std::size_t first = pairs.size() - count;

  BundleProblem problem;
  problem.focal_px = 0.5 * (camera.fx + camera.fy);
  problem.camera_from_world.push_back(Pose::identity());
  std::vector<PairInliers> inliers;
  for (std::size_t k = 0; k < count; ++k) {
    const WindowPair& pair = pairs[first + k];
    const PairPose& pose = pair.report.pose;
    problem.camera_from_world.push_back(pose.pose * problem.camera_from_world.back());
    const std::optional<MeasuredGeometry>& geometry = pair.report.two_view.geometry;
    inliers.push_back({&pair.matches, geometry ? &geometry->inliers : nullptr});
    const double length = pose.pose.t.norm();
    switch (pose.path) {
      case PosePath::essential:
        problem.length_priors.push_back(
            {k, length,
             std::max(options_.solver.length_sigma * length, options_.solver.min_length_sigma_m)});
        break;
      case PosePath::stationary:  // the points decide its rotation
        problem.relative_priors.push_back(
            {k, pose.pose, kPi, options_.stationary_translation_sigma_m});
        break;
      case PosePath::no_overlap:
      case PosePath::degenerate:
        problem.relative_priors.push_back({k, pose.pose, options_.heuristic_rotation_sigma,
                                           std::max(options_.heuristic_translation_sigma * length,
                                                    options_.solver.min_length_sigma_m)});
        break;
    }
  }
  problem.tracks = build_tracks(inliers, camera);
  triangulate_tracks(problem.tracks, problem.camera_from_world, problem.focal_px,
                     options_.triangulation);
  const BundleAdjustmentSummary summary = adjust_bundle(problem, options_.solver);
  pairs.back().report.bundle = summary;
  if (!summary.usable) return;
  for (std::size_t k = 0; k < count; ++k) {
    PairReport& report = pairs[first + k].report;
    report.pose.pose = problem.camera_from_world[k + 1] * problem.camera_from_world[k].inverse();
    add_amended(report, name());
  }
}

}  // namespace matchloc
