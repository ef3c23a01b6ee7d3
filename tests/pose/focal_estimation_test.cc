#include "pose/focal_estimation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/input_error.h"
#include "synthetic_views.h"

namespace matchloc {
namespace {

// A KITTI-sized camera with the principal point `offset` px right of and below the centre.
Camera centred_camera(double focal, double offset = 0) {
  Camera camera = testing::kitti_camera();
  camera.fx = camera.fy = focal;
  camera.cx = (camera.width - 1) / 2.0 + offset;
  camera.cy = (camera.height - 1) / 2.0 + offset;
  return camera;
}

std::vector<std::vector<Match>> pairs_of(const Camera& camera, int count, unsigned seed) {
  std::mt19937 rng(seed);
  testing::SceneSpec spec;
  spec.points = 300;
  spec.noise_px = 0.5;
  spec.outlier_ratio = 0.2;
  std::vector<std::vector<Match>> pairs;
  for (int k = 0; k < count; ++k) pairs.push_back(testing::make_pair(camera, spec, rng).matches);
  return pairs;
}

// Eight car-like pairs (turns up to 0.5 rad, 0.5 px noise, 20 % outliers) of a camera with
// the principal point at the centre pin the focal length to 2 %, whichever it is in the range.
TEST(FocalEstimation, RecoversTheFocalLengthOfSyntheticPairs) {
  for (const double focal : {550.0, 1000.0}) {
    const Camera camera = centred_camera(focal);
    const std::optional<FocalEstimate> estimate =
        estimate_focal_length(pairs_of(camera, 8, 11), camera.width, camera.height);
    ASSERT_TRUE(estimate.has_value()) << focal;
    EXPECT_NEAR(estimate->focal_px / focal, 1.0, 0.02) << estimate->focal_px << " for " << focal;
    EXPECT_EQ(estimate->pairs_used, 8u);
    EXPECT_EQ(estimate->cx, camera.cx);
    EXPECT_FALSE(estimate->at_bound);
    EXPECT_GT(estimate->contrast, 1.05) << "the scan must tell focal lengths apart";
    EXPECT_NEAR(estimate->fov_deg,
                2 * std::atan(camera.width / 2.0 / estimate->focal_px) * 180 / kPi, 1e-9);
  }
}

// With the search on, a principal point 10 px right of and below the centre is found to 5 px
// and the focal length still to 2 %.
TEST(FocalEstimation, FindsAPrincipalPointOffTheCentreWhenAsked) {
  const Camera camera = centred_camera(700, 10);
  FocalEstimationOptions options;
  options.principal_point_range = 0.05;
  const std::optional<FocalEstimate> estimate =
      estimate_focal_length(pairs_of(camera, 8, 5), camera.width, camera.height, options);
  ASSERT_TRUE(estimate.has_value());
  EXPECT_NEAR(estimate->focal_px / 700, 1.0, 0.02) << estimate->focal_px;
  EXPECT_NEAR(estimate->cx, camera.cx, 5);
  EXPECT_NEAR(estimate->cy, camera.cy, 5);
}

TEST(FocalEstimation, NoneWithoutEnoughMatchesAndOptionsChecked) {
  const Camera camera = centred_camera(700);
  std::vector<std::vector<Match>> pairs = pairs_of(camera, 2, 3);
  for (auto& pair : pairs) pair.resize(20);  // under min_inliers (30)
  EXPECT_FALSE(estimate_focal_length(pairs, camera.width, camera.height).has_value());
  EXPECT_FALSE(estimate_focal_length({}, camera.width, camera.height).has_value());
  FocalEstimationOptions options;
  options.min_fov_deg = 130;  // above max_fov_deg
  testing::expect_input_error(
      [&] { estimate_focal_length(pairs, camera.width, camera.height, options); },
      {"focal.fov_deg"});
}

}  // namespace
}  // namespace matchloc
