#include "ba/ground_plane.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"
#include "core/pose.h"
#include "support/cameras.h"

namespace matchloc {
namespace {

// A road `height_m` below camera a (`road_points` of it), seen 6-30 m ahead, tilted by `pitch`
// about camera x, with buildings and cars above it; camera b is `baseline_m` ahead. Matches from
// exact projections plus `noise_px`, and the true geometry (unit baseline) as what stage 1
// measured.
struct RoadScene {
  std::vector<Match> matches;
  MeasuredGeometry geometry;
  Eigen::Vector3d down;
};

RoadScene road_scene(const Camera& camera, double height_m, double baseline_m, double pitch,
                     double noise_px, int road_points = 80) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> lateral(-6, 6), ahead(6, 30), up(0.5, 8);
  std::normal_distribution<double> noise(0, noise_px);
  const Eigen::Matrix3d tilt = rotation_about(Eigen::Vector3d::UnitX(), pitch);
  RoadScene scene;
  scene.down = tilt * Eigen::Vector3d::UnitY();
  scene.geometry.R = rotation_about(Eigen::Vector3d::UnitY(), 0.03);
  scene.geometry.direction = Eigen::Vector3d(0.05, 0.0, -1.0).normalized();
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < road_points; ++i)  // on the road
    points.push_back(tilt * Eigen::Vector3d(lateral(rng), height_m, ahead(rng)) / baseline_m);
  for (int i = 0; i < 60; ++i)  // buildings and cars, above it
    points.push_back(tilt * Eigen::Vector3d(lateral(rng), height_m - up(rng), ahead(rng)) /
                     baseline_m);
  const auto project = [&](const Eigen::Vector3d& X) {
    return cv::Point2f(static_cast<float>(camera.fx * X.x() / X.z() + camera.cx + noise(rng)),
                       static_cast<float>(camera.fy * X.y() / X.z() + camera.cy + noise(rng)));
  };
  for (const Eigen::Vector3d& Xa : points) {
    const Eigen::Vector3d Xb = scene.geometry.R * Xa + scene.geometry.direction;
    if (Xb.z() < 1) continue;
    scene.geometry.inliers.push_back(static_cast<int>(scene.matches.size()));
    scene.matches.push_back({project(Xa), project(Xb)});
  }
  return scene;
}

TEST(GroundPlane, RecoversTheScaleOfALevelRoad) {
  const Camera camera = testing::kitti_camera();
  const RoadScene scene = road_scene(camera, 1.65, 8.25, 0, 0.3);
  const auto fit =
      fit_ground_plane(scene.matches, scene.geometry, camera, CameraMount{1.65, scene.down});
  ASSERT_TRUE(fit);
  EXPECT_TRUE(fit->confident);
  EXPECT_NEAR(fit->scale, 8.25, 0.02 * 8.25);  // 2 %
  EXPECT_GE(fit->inliers, 40);
  EXPECT_LT(fit->standard_error, 0.02);
}

TEST(GroundPlane, FollowsAPitchedCameraWithinTheNormalBound) {
  const Camera camera = testing::kitti_camera();
  const double pitch = 3.0 * kPi / 180;  // the mount says level: the fit must find the tilt
  const RoadScene scene = road_scene(camera, 1.5, 4.0, pitch, 0.2);
  GroundPlaneOptions options;
  options.fit_normal = true;
  const auto fit = fit_ground_plane(scene.matches, scene.geometry, camera,
                                    CameraMount{1.5, Eigen::Vector3d::UnitY()}, options);
  ASSERT_TRUE(fit);
  EXPECT_TRUE(fit->confident);
  EXPECT_NEAR(fit->scale, 4.0, 0.03 * 4.0);
  EXPECT_LT(std::acos(fit->normal.dot(scene.down)), 0.5 * kPi / 180);
}

TEST(GroundPlane, AHeldNormalTakesThePitchFromTheMount) {
  const Camera camera = testing::kitti_camera();
  const RoadScene scene = road_scene(camera, 1.5, 6.0, 3.0 * kPi / 180, 0.2);
  const auto held = fit_ground_plane(scene.matches, scene.geometry, camera,
                                     CameraMount{1.5, scene.down});  // calibrated: right
  ASSERT_TRUE(held && held->confident);
  EXPECT_NEAR(held->scale, 6.0, 0.02 * 6.0);
  EXPECT_EQ(held->normal, scene.down.normalized());
}

TEST(GroundPlane, NotConfidentWithoutARoad) {
  const Camera camera = testing::kitti_camera();
  const RoadScene scene = road_scene(camera, 1.65, 8.25, 0, 0.3, /*road_points=*/0);
  const auto fit =
      fit_ground_plane(scene.matches, scene.geometry, camera, CameraMount{1.65, scene.down});
  EXPECT_TRUE(!fit || (!fit->confident && !fit->weak));
}

// A road seen in a few points (6 of the triangulated ones on it) is too little to be sure of,
// but still a length to fall back on.
TEST(GroundPlane, AFewRoadPointsMakeAWeakPlane) {
  const Camera camera = testing::kitti_camera();
  const RoadScene scene = road_scene(camera, 1.65, 8.25, 0, 0.3, /*road_points=*/18);
  const auto fit =
      fit_ground_plane(scene.matches, scene.geometry, camera, CameraMount{1.65, scene.down});
  ASSERT_TRUE(fit);
  EXPECT_FALSE(fit->confident);
  EXPECT_TRUE(fit->weak);
  EXPECT_GE(fit->inliers, 4);
  EXPECT_NEAR(fit->scale, 8.25, 0.05 * 8.25);
  GroundPlaneOptions stricter;
  stricter.weak_min_inliers = fit->inliers + 1;
  const auto strict = fit_ground_plane(scene.matches, scene.geometry, camera,
                                       CameraMount{1.65, scene.down}, stricter);
  ASSERT_TRUE(strict);
  EXPECT_FALSE(strict->weak);
  stricter.weak_min_inliers = stricter.min_inliers + 1;
  EXPECT_THROW(fit_ground_plane(scene.matches, scene.geometry, camera,
                                CameraMount{1.65, scene.down}, stricter),
               InputError);
}

TEST(GroundPlane, NothingForAStationaryGeometryAndBadOptionsThrow) {
  const Camera camera = testing::kitti_camera();
  RoadScene scene = road_scene(camera, 1.65, 8.25, 0, 0.3);
  scene.geometry.model = GeometryModel::stationary;
  EXPECT_FALSE(fit_ground_plane(scene.matches, scene.geometry, camera, CameraMount{1.65}));
  scene.geometry.model = GeometryModel::essential;
  EXPECT_THROW(fit_ground_plane(scene.matches, scene.geometry, camera, CameraMount{0}), InputError);
  GroundPlaneOptions bad;
  bad.inlier_tolerance = 0;
  EXPECT_THROW(fit_ground_plane(scene.matches, scene.geometry, camera, CameraMount{1.65}, bad),
               InputError);
}

TEST(GroundPlane, TravelDirectionIsCameraBsCentreInCameraA) {
  MeasuredGeometry geometry;
  geometry.R = rotation_about(Eigen::Vector3d::UnitY(), 0.4);
  const Eigen::Vector3d centre = Eigen::Vector3d(0.3, -0.02, 1.0).normalized();
  geometry.direction = -(geometry.R * centre);  // t = -R c
  EXPECT_LT((travel_direction(geometry) - centre).norm(), 1e-12);
}

// A camera pitched 1 degree down towards a flat road (its true down is +y tilted by 1 degree about
// camera x) drives straight on, then turns; its directions of travel carry 0.3 degrees of noise,
// and one pair, rolling to a stop, 4 degrees. The mount says
// +y.
TEST(GroundPlane, LevelsTheHeldNormalWithTheDirectionsOfTravel) {
  const double pitch = 1.0 * kPi / 180;
  const Eigen::Matrix3d tilt = rotation_about(Eigen::Vector3d::UnitX(), pitch);
  const Eigen::Vector3d down = tilt * Eigen::Vector3d::UnitY();
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.3 * kPi / 180);
  const auto travel_at = [&](double heading, double error) {  // on the road, then noise
    const Eigen::Vector3d on_road =
        tilt * rotation_about(Eigen::Vector3d::UnitY(), heading) * Eigen::Vector3d::UnitZ();
    return Eigen::Vector3d(rotation_about(Eigen::Vector3d::UnitX(), error) * on_road);
  };
  std::vector<Eigen::Vector3d> straight, turning;
  for (int i = 0; i < 8; ++i) straight.push_back(travel_at(0.02 * i, noise(rng)));
  for (int i = 0; i < 8; ++i) turning.push_back(travel_at(0.15 * i, noise(rng)));
  straight.push_back(travel_at(0, 4.0 * kPi / 180));
  const double max_deviation = 5.0;
  const auto degrees_off = [&](const Eigen::Vector3d& n) {
    return std::acos(std::min(1.0, n.dot(down))) * 180 / kPi;
  };
  const Eigen::Vector3d up_right = Eigen::Vector3d::UnitY();
  EXPECT_NEAR(degrees_off(up_right), 1.0, 1e-9);
  EXPECT_LT(degrees_off(level_with_travel(straight, up_right, max_deviation)), 0.3);
  // Turning, part of the tilt is a roll about the mean direction of travel, which it leaves.
  EXPECT_LT(degrees_off(level_with_travel(turning, up_right, max_deviation)), 0.6);
  // The roll is what driving straight leaves open: held at the mount's.
  const Eigen::Vector3d rolled = rotation_about(Eigen::Vector3d::UnitZ(), 0.02) * up_right;
  const Eigen::Vector3d levelled = level_with_travel(straight, rolled, max_deviation);
  EXPECT_NEAR(levelled.x(), rolled.x(), 2e-3);
  // Nothing to level with, or directions that put the road steeper than the bound (a camera in
  // someone's hand): the mount's own.
  EXPECT_EQ(level_with_travel({}, up_right, max_deviation), up_right);
  EXPECT_EQ(level_with_travel({Eigen::Vector3d::Zero()}, up_right, max_deviation), up_right);
  const std::vector<Eigen::Vector3d> steep(3, Eigen::Vector3d(0, 0.5, 1));
  EXPECT_EQ(level_with_travel(steep, up_right, max_deviation), up_right);
  // A tilt within its noise: the mount's (here one already levelled).
  std::vector<Eigen::Vector3d> noisy;
  for (int i = 0; i < 8; ++i)
    noisy.push_back(travel_at(0.02 * i, 0.2 * kPi / 180 * (i % 2 ? 1 : -1)));
  EXPECT_EQ(level_with_travel(noisy, down, max_deviation), down);
  EXPECT_EQ(level_with_travel({straight[0], straight[1]}, up_right, max_deviation), up_right);
}

}  // namespace
}  // namespace matchloc
