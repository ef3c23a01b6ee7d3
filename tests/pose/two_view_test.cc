#include "pose/two_view.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "synthetic_views.h"

namespace matchloc {
namespace {

using testing::direction_error;
using testing::kitti_camera;
using testing::make_pair;
using testing::rotation_error;
using testing::SceneSpec;

constexpr double kPi = 3.14159265358979323846;
// What counts as a failed estimate of one pair.
constexpr double kMaxRotationError = 0.01;            // rad
constexpr double kMaxDirectionError = 2 * kPi / 180;  // 2 degrees

struct Case {
  double noise_px, outlier_ratio;
  int max_failures;  // of 100 seeds
};

// 100 random scenes and motions per case: the corners and the centre of noise 0-1 px and
// outliers 0-50 %. The bounds hold a margin over what the estimator
// does; at 1 px noise the paper's 0.9 px threshold leaves out about half of the true inliers,
// so with half of the matches outliers some scenes with a short baseline to far points miss the
// 2 degree direction bound.
class EssentialFailures : public ::testing::TestWithParam<Case> {};

TEST_P(EssentialFailures, StayWithinTheBound) {
  const Case c = GetParam();
  const Camera camera = kitti_camera();
  int failures = 0;
  for (unsigned seed = 0; seed < 100; ++seed) {
    std::mt19937 rng(seed);
    const auto pair = make_pair(camera, SceneSpec{150, c.noise_px, c.outlier_ratio}, rng);
    const TwoViewResult result = estimate_two_view(pair.matches, camera, 1.0, PoseOptions{});
    const bool failed = result.path != PosePath::essential ||
                        rotation_error(result.pose.R, pair.b_from_a.R) > kMaxRotationError ||
                        direction_error(result.direction, pair.b_from_a.t) > kMaxDirectionError;
    failures += failed;
  }
  EXPECT_LE(failures, c.max_failures);
}

INSTANTIATE_TEST_SUITE_P(NoiseAndOutliers, EssentialFailures,
                         ::testing::Values(Case{0.0, 0.0, 0}, Case{1.0, 0.0, 3}, Case{0.0, 0.5, 1},
                                           Case{0.5, 0.25, 2}, Case{1.0, 0.5, 20}));

// A clean pair: 150 exact correspondences of a random motion.
testing::SyntheticPair clean_pair(unsigned seed, const Camera& camera = kitti_camera()) {
  std::mt19937 rng(seed);
  return make_pair(camera, SceneSpec{}, rng);
}

std::vector<Match> with_confidence(std::vector<Match> matches, float confidence) {
  for (Match& m : matches) m.confidence = confidence;
  return matches;
}

// The estimate of a clean pair, which takes the essential-matrix path.
TwoViewResult estimate_clean(unsigned seed, double dt, const PoseOptions& options) {
  const TwoViewResult result =
      estimate_two_view(clean_pair(seed).matches, kitti_camera(), dt, options);
  EXPECT_EQ(result.path, PosePath::essential);
  return result;
}

TEST(TwoView, FixedMagnitudeScalesTheUnitDirection) {
  PoseOptions options;
  options.fixed_translation_m = 7.5;
  const TwoViewResult result = estimate_clean(1, 1.3, options);
  EXPECT_NEAR(result.direction.norm(), 1.0, 1e-9);
  EXPECT_NEAR((result.pose.t - 7.5 * result.direction).norm(), 0.0, 1e-9);
  EXPECT_EQ(result.matches, 150);
  EXPECT_EQ(result.confident, 150);
  EXPECT_GE(result.inliers, 140);
  EXPECT_GE(result.estimate_ms, 0.0);
}

TEST(TwoView, SpeedTimesIntervalGivesTheMagnitude) {
  PoseOptions options;
  options.speed_mps = 6.0;
  EXPECT_NEAR(estimate_clean(2, 2.5, options).pose.t.norm(), 15.0, 1e-9);
  EXPECT_DOUBLE_EQ(translation_magnitude(0.5, options), 3.0);
  EXPECT_THROW(translation_magnitude(-1.0, options), std::invalid_argument);
  EXPECT_THROW(translation_magnitude(std::nan(""), options), std::invalid_argument);
  options.speed_mps = 0;  // off: the fixed magnitude, whatever the interval
  EXPECT_DOUBLE_EQ(translation_magnitude(-1.0, options), 10.0);
}

TEST(TwoView, TooFewConfidentMatchesTakeTheNoOverlapPath) {
  const auto pair = clean_pair(3);
  PoseOptions options;  // min_confidence 0.5, min_confident_matches 30
  std::vector<Match> matches = with_confidence(pair.matches, 0.4f);
  for (int i = 0; i < 29; ++i) matches[i].confidence = 0.9f;
  const TwoViewResult result = estimate_two_view(matches, kitti_camera(), 1.0, options);
  EXPECT_EQ(result.path, PosePath::no_overlap);
  EXPECT_EQ(result.confident, 29);
  EXPECT_NEAR(rotation_error(result.pose.R, rotation_about(Eigen::Vector3d::UnitY(), kPi)), 0,
              1e-12);
  // Camera b's centre 10 m ahead of a along a's optical axis.
  EXPECT_NEAR((result.pose.inverse().t - Eigen::Vector3d(0, 0, 10)).norm(), 0, 1e-9);
  EXPECT_EQ(result.direction, Eigen::Vector3d::Zero());

  matches[29].confidence = 0.5f;  // the 30th confident match: enough
  EXPECT_EQ(estimate_two_view(matches, kitti_camera(), 1.0, options).path, PosePath::essential);
}

TEST(TwoView, NoOverlapAxisHeadingAndSpeedAreConfigurable) {
  PoseOptions options;
  options.no_overlap_axis = Eigen::Vector3d::UnitX();  // a camera mounted on its side
  options.no_overlap_heading = Eigen::Vector3d(0, -2, 0);
  options.speed_mps = 4.0;
  const TwoViewResult result = estimate_two_view({}, kitti_camera(), 0.5, options);
  EXPECT_EQ(result.path, PosePath::no_overlap);
  EXPECT_NEAR(rotation_error(result.pose.R, rotation_about(Eigen::Vector3d::UnitX(), kPi)), 0,
              1e-12);
  EXPECT_NEAR((result.pose.inverse().t - Eigen::Vector3d(0, -2, 0)).norm(), 0, 1e-9);
}

TEST(TwoView, MatchesWithoutCommonGeometryAreDegenerate) {
  // Confident matches between unrelated random pixels: no essential matrix has enough inliers.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> x(0, 1226), y(0, 370);
  std::vector<Match> matches;
  for (int i = 0; i < 60; ++i) matches.push_back({{x(rng), y(rng)}, {x(rng), y(rng)}, 1.f});
  PoseOptions options;
  options.min_inliers = 40;
  const TwoViewResult result = estimate_two_view(matches, kitti_camera(), 1.0, options);
  EXPECT_EQ(result.path, PosePath::degenerate);
  EXPECT_LT(result.inliers, 40);
  EXPECT_NEAR(rotation_angle(result.pose.R), kPi, 1e-9);  // the same heuristic pose
}

TEST(TwoView, AStopGivesThePureRotationAndNoTranslation) {
  // The camera turned by 3 degrees without moving: the rays of every match are related by R.
  const Camera camera = kitti_camera();
  const Eigen::Matrix3d R = rotation_about(Eigen::Vector3d(0.1, 1, 0), 0.05);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(100, 1100), v(20, 350);
  std::normal_distribution<double> noise(0, 0.3);
  std::vector<Match> matches;
  while (matches.size() < 200) {
    const Eigen::Vector3d ray((u(rng) - camera.cx) / camera.fx, (v(rng) - camera.cy) / camera.fy,
                              1);
    const Eigen::Vector3d turned = R * ray;
    const cv::Point2f b(camera.fx * turned.x() / turned.z() + camera.cx + noise(rng),
                        camera.fy * turned.y() / turned.z() + camera.cy + noise(rng));
    matches.push_back({{static_cast<float>(camera.fx * ray.x() + camera.cx),
                        static_cast<float>(camera.fy * ray.y() + camera.cy)},
                       b,
                       1.f});
  }
  PoseOptions options;
  options.speed_mps = 10;  // the speed heuristic must not move a car that stands still
  const TwoViewResult result = estimate_two_view(matches, camera, 1.0, options);
  EXPECT_EQ(result.path, PosePath::stationary);
  EXPECT_LT(rotation_error(result.pose.R, R), 1e-3);
  EXPECT_EQ(result.pose.t.norm(), 0.0);
}

TEST(TwoView, AMovingCameraIsNotStationary) {
  // Points 5-60 m away and a metre-scale forward motion give parallax well above 1.5 px.
  for (unsigned seed = 0; seed < 10; ++seed) {
    const auto pair = clean_pair(seed);
    EXPECT_EQ(estimate_two_view(pair.matches, kitti_camera(), 1.0, PoseOptions{}).path,
              PosePath::essential)
        << seed;
  }
}

TEST(TwoView, UndistortsWithTheCameraDistortion) {
  Camera camera = kitti_camera();
  camera.dist = {-0.3, 0.1, 0.0, 0.0, 0.0};  // about 100 px at the image corners
  double worst_rotation = 0, worst_direction = 0;
  int inliers = 0, inliers_ignoring = 0;
  for (unsigned seed = 0; seed < 10; ++seed) {
    const auto pair = clean_pair(seed, camera);  // projected through the distortion
    const TwoViewResult result = estimate_two_view(pair.matches, camera, 1.0, PoseOptions{});
    ASSERT_EQ(result.path, PosePath::essential);
    worst_rotation = std::max(worst_rotation, rotation_error(result.pose.R, pair.b_from_a.R));
    worst_direction = std::max(worst_direction, direction_error(result.direction, pair.b_from_a.t));
    inliers += result.inliers;
    inliers_ignoring += estimate_two_view(pair.matches, kitti_camera(), 1.0, PoseOptions{}).inliers;
  }
  EXPECT_LT(worst_rotation, 2e-4);  // undistortPoints iterates to about 5e-5
  EXPECT_LT(worst_direction, 1e-3);
  EXPECT_GE(inliers, 1450);  // of 1500 exact correspondences
  // The distortion matters: the same matches without it fit no single essential matrix.
  EXPECT_LE(inliers_ignoring, 1200);
}

TEST(TwoView, FewerThanFivePointsAreDegenerate) {
  PoseOptions options;
  options.min_confident_matches = 0;
  const auto pair = clean_pair(6);
  const std::vector<Match> four(pair.matches.begin(), pair.matches.begin() + 4);
  EXPECT_EQ(estimate_two_view(four, kitti_camera(), 1.0, options).path, PosePath::degenerate);
}

TEST(TwoView, RejectsOptionsOutOfRange) {
  for (const auto& change : std::vector<void (*)(PoseOptions&)>{
           [](PoseOptions& o) { o.prob = 1.0; }, [](PoseOptions& o) { o.threshold_px = 0; },
           [](PoseOptions& o) { o.max_iterations = 0; },
           [](PoseOptions& o) { o.fixed_translation_m = -1; },
           [](PoseOptions& o) { o.speed_mps = std::nan(""); },
           [](PoseOptions& o) { o.no_overlap_axis.setZero(); },
           [](PoseOptions& o) { o.no_overlap_heading.setZero(); }}) {
    PoseOptions options;
    change(options);
    EXPECT_THROW(validate(options), InputError);
    EXPECT_THROW(estimate_two_view({}, kitti_camera(), 1.0, options), InputError);
  }
  EXPECT_NO_THROW(validate(PoseOptions{}));
}

TEST(TwoView, RobustMethodsByName) {
  for (const std::string name : {"ransac", "magsac", "gc-ransac"})
    EXPECT_EQ(to_string(parse_robust_method(name)), name);
  try {
    parse_robust_method("lmeds");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lmeds"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("ransac, magsac, gc-ransac"), std::string::npos);
  }
}

TEST(TwoView, UsacMethodsRecoverTheMotion) {
  for (const RobustMethod method : {RobustMethod::magsac, RobustMethod::gc_ransac}) {
    std::mt19937 rng(5);
    const auto pair = make_pair(kitti_camera(), SceneSpec{150, 0.5, 0.3}, rng);
    PoseOptions options;
    options.method = method;
    const TwoViewResult result = estimate_two_view(pair.matches, kitti_camera(), 1.0, options);
    ASSERT_EQ(result.path, PosePath::essential) << to_string(method);
    EXPECT_LT(rotation_error(result.pose.R, pair.b_from_a.R), kMaxRotationError);
    EXPECT_LT(direction_error(result.direction, pair.b_from_a.t), kMaxDirectionError);
  }
}

TEST(TwoView, PathNames) {
  EXPECT_EQ(to_string(PosePath::essential), "essential");
  EXPECT_EQ(to_string(PosePath::no_overlap), "no_overlap");
  EXPECT_EQ(to_string(PosePath::degenerate), "degenerate");
}

}  // namespace
}  // namespace matchloc
