#include "ba/bundle_adjustment.h"

#include <gtest/gtest.h>

#include <random>

#include "ba/tracks.h"
#include "core/pose.h"
#include "support/street_scene.h"

namespace matchloc {
namespace {

using testing::Scene;
using testing::street;

std::vector<PairInliers> pair_inliers(const Scene& scene) {
  std::vector<PairInliers> pairs;
  for (std::size_t k = 0; k < scene.matches.size(); ++k)
    pairs.push_back({&scene.matches[k], &scene.inliers[k]});
  return pairs;
}

// The mean over frames of the rotation error and of the centre's distance from the truth.
std::pair<double, double> pose_errors(const std::vector<Pose>& estimate,
                                      const std::vector<Pose>& truth) {
  double rotation = 0, centre = 0;
  for (std::size_t f = 1; f < truth.size(); ++f) {
    rotation += rotation_angle(estimate[f].R * truth[f].R.transpose());
    centre += (estimate[f].inverse().t - truth[f].inverse().t).norm();
  }
  const double n = static_cast<double>(truth.size() - 1);
  return {rotation / n, centre / n};
}

TEST(Tracks, ChainThePairsThroughSharedFeatures) {
  const Scene scene = street(4, 0);
  const std::vector<Track> tracks = build_tracks(pair_inliers(scene), scene.camera);
  std::size_t through_all = 0;
  for (const Track& track : tracks) {
    for (std::size_t i = 1; i < track.observations.size(); ++i)
      EXPECT_EQ(track.observations[i].frame, track.observations[i - 1].frame + 1);
    through_all += track.observations.size() == 4;
  }
  EXPECT_GT(through_all, 100u);
  // No point is split over two tracks: as many tracks as points seen in some pair.
  std::size_t seen = 0;
  for (std::size_t i = 0; i < scene.points.size(); ++i) {
    bool in_any = false;
    for (const auto& matches : scene.matches)
      for (const Match& m : matches) in_any |= m.index_a == static_cast<int>(i);
    seen += in_any;
  }
  EXPECT_EQ(tracks.size(), seen);
}

TEST(Tracks, MatchesWithoutFeaturesStayInTheirPair) {
  Scene scene = street(3, 0);
  for (auto& matches : scene.matches)
    for (Match& m : matches) m.index_a = m.index_b = Match::kNoFeature;
  for (const Track& track : build_tracks(pair_inliers(scene), scene.camera))
    EXPECT_EQ(track.observations.size(), 2u);
}

TEST(Tracks, TriangulateAtTheTruePointsWithTheTruePoses) {
  const Scene scene = street(4, 0);
  std::vector<Track> tracks = build_tracks(pair_inliers(scene), scene.camera);
  triangulate_tracks(tracks, scene.camera_from_world, scene.camera.fx);
  std::size_t triangulated = 0;
  for (const Track& track : tracks) {
    if (!track.triangulated) continue;
    ++triangulated;
    // Pixel coordinates are floats: a few centimetres at 60 m.
    double nearest = 1e9;
    for (const Eigen::Vector3d& X : scene.points)
      nearest = std::min(nearest, (X - track.point).norm() / X.norm());
    EXPECT_LT(nearest, 2e-3);
    EXPECT_LT(track.max_reprojection_px, 0.05);
  }
  EXPECT_GT(triangulated, tracks.size() * 9 / 10);
}

TEST(BundleAdjustment, ReducesTheErrorOfPerturbedPoses) {
  const Scene scene = street(5, 0.5);
  BundleProblem problem;
  problem.focal_px = scene.camera.fx;
  std::mt19937 rng(11);
  std::normal_distribution<double> angle(0, 0.01), offset(0, 0.3);
  for (std::size_t f = 0; f < scene.camera_from_world.size(); ++f) {
    Pose pose = scene.camera_from_world[f];
    if (f > 0) {
      pose.R =
          rotation_about(Eigen::Vector3d(angle(rng), angle(rng), angle(rng)).normalized(), 0.01) *
          pose.R;
      pose.t += Eigen::Vector3d(offset(rng), offset(rng), offset(rng));
    }
    problem.camera_from_world.push_back(pose);
  }
  for (std::size_t k = 0; k + 1 < scene.camera_from_world.size(); ++k) {
    const double length =
        (scene.camera_from_world[k + 1].inverse().t - scene.camera_from_world[k].inverse().t)
            .norm();
    problem.length_priors.push_back({k, length, 0.1 * length});
  }
  problem.tracks = build_tracks(pair_inliers(scene), scene.camera);
  TriangulationOptions loose;
  loose.max_reprojection_px = 50;  // the perturbed poses reproject badly
  triangulate_tracks(problem.tracks, problem.camera_from_world, problem.focal_px, loose);
  const auto [rotation_before, centre_before] =
      pose_errors(problem.camera_from_world, scene.camera_from_world);

  BundleAdjustmentOptions options;
  options.max_iterations = 50;
  const BundleAdjustmentSummary summary = adjust_bundle(problem, options);
  ASSERT_TRUE(summary.usable);
  EXPECT_GT(summary.points, 200u);
  EXPECT_LT(summary.final_rms_px, 0.8);  // the noise is 0.5 px a coordinate
  EXPECT_LT(summary.final_rms_px, summary.initial_rms_px / 5);
  const auto [rotation_after, centre_after] =
      pose_errors(problem.camera_from_world, scene.camera_from_world);
  EXPECT_LT(rotation_after, rotation_before / 10) << rotation_before << " rad before";
  EXPECT_LT(centre_after, centre_before / 3) << centre_before << " m before";
  EXPECT_LT(rotation_after, 5e-4);
  EXPECT_EQ(problem.camera_from_world[0].R, scene.camera_from_world[0].R);  // held fixed
}

TEST(BundleAdjustment, RejectsPriorsOnFramesItDoesNotHave) {
  BundleProblem problem;
  problem.camera_from_world = {Pose::identity(), Pose::identity()};
  problem.length_priors.push_back({1, 1.0, 0.1});
  EXPECT_THROW(adjust_bundle(problem, {}), std::invalid_argument);
}

}  // namespace
}  // namespace matchloc
