// The window bundle adjustment as the pipeline runs it (adjust_pairs): which pairs the points
// move and which a prior holds.
#include "pipeline/bundle_stage.h"

#include <gtest/gtest.h>

#include "support/street_scene.h"

namespace matchloc {
namespace {

// Two pairs of an exact street, the second measured on its first `weak_inliers` matches only,
// both given their true lengths; the second's two-view rotation 0.01 rad off the truth. Returns
// the second pair's rotation error after the adjustment.
double second_rotation_error_after(int weak_inliers, const BundleOptions& options) {
  testing::Scene scene = testing::street(3, 0);
  scene.matches[1].resize(weak_inliers);
  scene.inliers[1].resize(weak_inliers);
  std::vector<PairReport> pairs(2);
  std::vector<const std::vector<Match>*> matches;
  std::vector<PairReport*> reports;
  for (std::size_t k = 0; k < 2; ++k) {
    PairReport& pair = pairs[k];
    pair.from = k;
    pair.to = k + 1;
    pair.pose.path = PosePath::essential;
    pair.pose.pose = scene.camera_from_world[k + 1] * scene.camera_from_world[k].inverse();
    MeasuredGeometry geometry;
    geometry.inliers = scene.inliers[k];
    pair.two_view.geometry = geometry;
    matches.push_back(&scene.matches[k]);
    reports.push_back(&pair);
  }
  const Pose truth = pairs[1].pose.pose;
  pairs[1].pose.pose.R = rotation_about(Eigen::Vector3d::UnitY(), 0.01) * truth.R;
  const BundleAdjustmentSummary summary =
      adjust_pairs(reports, matches, scene.camera, options, 600, 20);
  EXPECT_TRUE(summary.usable);
  return rotation_angle(pairs[1].pose.pose.R * truth.R.transpose());
}

// A pair measured on 12 inliers keeps its two-view rotation (0.01 rad off) within its prior:
// its few points, exact here but as noisy as any in a real one, do not move it far. The same
// pair on all its inliers, or with the prior turned off, is moved to the truth.
TEST(BundleStage, HoldsAPairOnFewInliersNearItsTwoViewPose) {
  if (!bundle_adjustment_available()) GTEST_SKIP() << "built without Ceres";
  const BundleOptions options;
  ASSERT_GT(options.weak_pair_inliers, 12);
  const double held = second_rotation_error_after(12, options);
  EXPECT_GT(held, 0.004);
  const double strong = second_rotation_error_after(200, options);
  EXPECT_LT(strong, 0.001);
  BundleOptions free = options;
  free.weak_pair_inliers = 0;
  const double freed = second_rotation_error_after(12, free);
  EXPECT_LT(freed, 0.002);
}

}  // namespace
}  // namespace matchloc
