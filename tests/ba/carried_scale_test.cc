#include "ba/carried_scale.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "core/pose.h"

namespace matchloc {
namespace {

// Three cameras moving forward 5 m, then 8 m, through points 8-60 m ahead; feature k of each
// frame is point k, so the matches of both pairs carry shared indices into frame 1.
struct ThreeViews {
  Camera camera;
  std::vector<Match> first, second;  // 0 -> 1, 1 -> 2
  MeasuredGeometry g01, g12;
};

ThreeViews three_views(double noise_px) {
  ThreeViews v;
  v.camera.fx = v.camera.fy = 700;
  v.camera.cx = 600;
  v.camera.cy = 180;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(-15, 15), y(-4, 1.6), z(8, 60);
  std::normal_distribution<double> noise(0, noise_px);
  const Pose c1_from_c0{rotation_about(Eigen::Vector3d::UnitY(), 0.02), {0.1, 0, -5}};
  const Pose c2_from_c1{rotation_about(Eigen::Vector3d::UnitY(), -0.03), {-0.2, 0, -8}};
  const auto project = [&](const Eigen::Vector3d& X) {
    return cv::Point2f(static_cast<float>(700 * X.x() / X.z() + 600 + noise(rng)),
                       static_cast<float>(700 * X.y() / X.z() + 180 + noise(rng)));
  };
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d X0(x(rng), y(rng), z(rng));
    const Eigen::Vector3d X1 = c1_from_c0 * X0, X2 = c2_from_c1 * X1;
    if (X1.z() < 2 || X2.z() < 2) continue;
    v.g01.inliers.push_back(static_cast<int>(v.first.size()));
    v.first.push_back({project(X0), project(X1), 1.f, k, k});
    v.g12.inliers.push_back(static_cast<int>(v.second.size()));
    v.second.push_back({project(X1), project(X2), 1.f, k, k});
  }
  v.g01.R = c1_from_c0.R;
  v.g01.direction = c1_from_c0.t.normalized();
  v.g12.R = c2_from_c1.R;
  v.g12.direction = c2_from_c1.t.normalized();
  return v;
}

TEST(CarriedScale, RatioOfConsecutiveBaselines) {
  const ThreeViews v = three_views(0.3);
  const auto carried = carried_scale(v.first, v.g01, v.second, v.g12, v.camera);
  ASSERT_TRUE(carried);
  EXPECT_TRUE(carried->confident);
  const double truth = Eigen::Vector3d(-0.2, 0, -8).norm() / Eigen::Vector3d(0.1, 0, -5).norm();
  EXPECT_NEAR(carried->ratio, truth, 0.01 * truth);
  EXPECT_GT(carried->points, 100);
}

TEST(CarriedScale, NoSharedFeaturesNoRatioAndDenseMatchesNothing) {
  ThreeViews v = three_views(0.3);
  for (Match& m : v.second) m.index_a += 1000;  // frame 1's features no longer shared
  const auto apart = carried_scale(v.first, v.g01, v.second, v.g12, v.camera);
  ASSERT_TRUE(apart);
  EXPECT_EQ(apart->points, 0);
  EXPECT_FALSE(apart->confident);
  for (Match& m : v.second) m.index_a = Match::kNoFeature;  // a dense matcher's
  EXPECT_FALSE(carried_scale(v.first, v.g01, v.second, v.g12, v.camera));
  CarriedScaleOptions bad;
  bad.min_points = 0;
  EXPECT_THROW(carried_scale(v.first, v.g01, v.second, v.g12, v.camera, bad), InputError);
}

}  // namespace
}  // namespace matchloc
