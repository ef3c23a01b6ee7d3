#include "pose/two_view.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "pose/heuristics.h"
#include "pose/relative_pose_polish.h"
#include "synthetic_views.h"

namespace matchloc {
namespace {

using testing::direction_error;
using testing::kitti_camera;
using testing::kMaxDirectionError;  // beyond these, an estimate of one pair has failed
using testing::kMaxRotationError;
using testing::make_pair;
using testing::rotation_error;
using testing::SceneSpec;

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
    const TwoViewResult result = estimate_two_view(pair.matches, camera, TwoViewOptions{});
    const bool failed =
        !result.geometry || result.geometry->model != GeometryModel::essential ||
        rotation_error(result.geometry->R, pair.b_from_a.R) > kMaxRotationError ||
        direction_error(result.geometry->direction, pair.b_from_a.t) > kMaxDirectionError;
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

TEST(TwoView, MeasuresTheEssentialMatrixWithItsInliersAndCost) {
  const testing::SyntheticPair pair = clean_pair(1);
  const TwoViewResult result = estimate_two_view(pair.matches, kitti_camera(), TwoViewOptions{});
  ASSERT_TRUE(result.geometry);
  const MeasuredGeometry& g = *result.geometry;
  EXPECT_EQ(result.failure, MeasurementFailure::none);
  EXPECT_NEAR(g.direction.norm(), 1.0, 1e-9);
  EXPECT_EQ(result.matches, 150);
  EXPECT_EQ(result.confident, 150);
  EXPECT_GE(result.estimator_inliers, 140);
  // Exact correspondences: every one lies on the polished epipolar geometry, at no cost.
  EXPECT_EQ(g.inliers.size(), 150u);
  EXPECT_LT(g.cost, 1e-12);
  // E is that of the measured R and direction: x_b^T E x_a = 0 for the true rays.
  for (int i : {0, 50, 149}) {
    const Match& m = pair.matches[static_cast<std::size_t>(i)];
    const Camera c = kitti_camera();
    const Eigen::Vector3d a((m.a.x - c.cx) / c.fx, (m.a.y - c.cy) / c.fy, 1);
    const Eigen::Vector3d b((m.b.x - c.cx) / c.fx, (m.b.y - c.cy) / c.fy, 1);
    EXPECT_NEAR(b.dot(g.E * a), 0.0, 1e-6) << i;  // float pixels: ~1e-8
  }
}

TEST(TwoView, InlierIndicesNameTheCallersMatches) {
  // Unconfident matches in front and outliers among them: the indices skip both.
  std::vector<Match> matches = clean_pair(2).matches;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> x(0, 1226), y(0, 370);
  for (int i = 0; i < 20; ++i)
    matches.insert(matches.begin(), {{x(rng), y(rng)}, {x(rng), y(rng)}, 0.1f});
  for (int i = 0; i < 10; ++i) matches.push_back({{x(rng), y(rng)}, {x(rng), y(rng)}, 1.f});
  const TwoViewResult result = estimate_two_view(matches, kitti_camera(), TwoViewOptions{});
  ASSERT_TRUE(result.geometry);
  std::vector<int> expected(150);
  for (int i = 0; i < 150; ++i) expected[static_cast<std::size_t>(i)] = 20 + i;
  EXPECT_EQ(result.geometry->inliers, expected);
}

// 60 of 150 exact matches moved off their epipolar lines to a Sampson distance of 1.3-1.7 times
// the 0.9 px threshold: the robust estimator counts at most a sixth of them (its E is that of a
// sample, not the truth: 3 measured), the final inlier set none, and the 90 others are all kept;
// a threshold twice as wide takes nearly all (49 measured).
TEST(TwoView, MatchesJustPastTheThresholdAreOutliers) {
  const Camera camera = kitti_camera();
  testing::SyntheticPair pair = clean_pair(4, camera);
  const TwoViewOptions options;
  const Eigen::Matrix3d E = essential_matrix({pair.b_from_a.R, pair.b_from_a.t});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> factor(1.3, 1.7);
  const auto ray = [&](const cv::Point2f& p) {
    return Eigen::Vector3d((p.x - camera.cx) / camera.fx, (p.y - camera.cy) / camera.fy, 1);
  };
  for (std::size_t i = 0; i < 60; ++i) {
    Match& m = pair.matches[2 * i];  // every other one of the first 120
    // The normal of b's epipolar line, then the step along it that gives the wanted distance
    // (the Sampson distance is linear in a step along the normal, up to its denominator).
    const Eigen::Vector3d line = E * ray(m.a);
    const Eigen::Vector2d normal = line.head<2>().normalized();
    const double target_px = factor(rng) * options.ransac.threshold_px * (i % 2 ? 1 : -1);
    const auto distance_px = [&](double step) {
      const cv::Point2f b(m.b.x + static_cast<float>(step * normal.x()),
                          m.b.y + static_cast<float>(step * normal.y()));
      Rays rays{ray(m.a), ray(b)};
      return sampson_distances(E, rays)[0] * camera.fx;
    };
    const double step = target_px / distance_px(1.0);
    ASSERT_NEAR(distance_px(step), target_px, 0.02) << i;
    m.b.x += static_cast<float>(step * normal.x());
    m.b.y += static_cast<float>(step * normal.y());
  }
  const TwoViewResult result = estimate_two_view(pair.matches, camera, options);
  ASSERT_TRUE(result.geometry);
  EXPECT_LE(result.estimator_inliers, 100);
  EXPECT_GE(result.estimator_inliers, 85);
  const std::vector<int>& inliers = result.geometry->inliers;
  EXPECT_EQ(inliers.size(), 90u);
  for (int i : inliers) EXPECT_TRUE(i >= 120 || i % 2 == 1) << i << " is off its line";
}

TEST(TwoView, TooFewConfidentMatchesMeasureNothing) {
  const auto pair = clean_pair(3);
  TwoViewOptions options;  // min_confidence 0.5, min_confident_matches 30
  std::vector<Match> matches = with_confidence(pair.matches, 0.4f);
  for (int i = 0; i < 29; ++i) matches[i].confidence = 0.9f;
  const TwoViewResult result = estimate_two_view(matches, kitti_camera(), options);
  EXPECT_FALSE(result.geometry);
  EXPECT_EQ(result.failure, MeasurementFailure::no_overlap);
  EXPECT_EQ(result.confident, 29);
  EXPECT_EQ(apply_heuristics(result, 1.0, HeuristicOptions{}).path, PosePath::no_overlap);

  matches[29].confidence = 0.5f;  // the 30th confident match: enough
  EXPECT_TRUE(estimate_two_view(matches, kitti_camera(), options).geometry);
}

TEST(TwoView, MatchesWithoutCommonGeometryAreDegenerate) {
  // Confident matches between unrelated random pixels: no essential matrix has enough inliers.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> x(0, 1226), y(0, 370);
  std::vector<Match> matches;
  for (int i = 0; i < 60; ++i) matches.push_back({{x(rng), y(rng)}, {x(rng), y(rng)}, 1.f});
  TwoViewOptions options;
  options.min_inliers = 40;
  const TwoViewResult result = estimate_two_view(matches, kitti_camera(), options);
  EXPECT_FALSE(result.geometry);
  EXPECT_EQ(result.failure, MeasurementFailure::degenerate);
  EXPECT_LT(result.estimator_inliers, 40);
  const PairPose posed = apply_heuristics(result, 1.0, HeuristicOptions{});
  EXPECT_EQ(posed.path, PosePath::degenerate);
  EXPECT_NEAR(rotation_angle(posed.pose.R), kPi, 1e-9);  // the no-overlap heuristic's pose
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
  const TwoViewResult result = estimate_two_view(matches, camera, TwoViewOptions{});
  ASSERT_TRUE(result.geometry);
  EXPECT_EQ(result.geometry->model, GeometryModel::stationary);
  EXPECT_LT(rotation_error(result.geometry->R, R), 1e-3);
  EXPECT_GE(result.geometry->inliers.size(), 190u);  // noise 0.3 px against a 1.5 px tolerance
  HeuristicOptions heuristics;
  heuristics.scale_source = ScaleSource::speed;
  heuristics.speed_mps = 10;  // the speed heuristic must not move a car that stands still
  const PairPose posed = apply_heuristics(result, 1.0, heuristics);
  EXPECT_EQ(posed.path, PosePath::stationary);
  EXPECT_EQ(posed.pose.t.norm(), 0.0);
}

TEST(TwoView, AMovingCameraIsNotStationary) {
  // Points 5-60 m away and a metre-scale forward motion give parallax well above 1.5 px.
  for (unsigned seed = 0; seed < 10; ++seed) {
    const auto pair = clean_pair(seed);
    const TwoViewResult result = estimate_two_view(pair.matches, kitti_camera(), TwoViewOptions{});
    ASSERT_TRUE(result.geometry) << seed;
    EXPECT_EQ(result.geometry->model, GeometryModel::essential) << seed;
  }
}

TEST(TwoView, UndistortsWithTheCameraDistortion) {
  Camera camera = kitti_camera();
  camera.dist = {-0.3, 0.1, 0.0, 0.0, 0.0};  // about 100 px at the image corners
  double worst_rotation = 0, worst_direction = 0;
  int inliers = 0, inliers_ignoring = 0;
  for (unsigned seed = 0; seed < 10; ++seed) {
    const auto pair = clean_pair(seed, camera);  // projected through the distortion
    const TwoViewResult result = estimate_two_view(pair.matches, camera, TwoViewOptions{});
    ASSERT_TRUE(result.geometry);
    worst_rotation = std::max(worst_rotation, rotation_error(result.geometry->R, pair.b_from_a.R));
    worst_direction =
        std::max(worst_direction, direction_error(result.geometry->direction, pair.b_from_a.t));
    inliers += result.estimator_inliers;
    inliers_ignoring +=
        estimate_two_view(pair.matches, kitti_camera(), TwoViewOptions{}).estimator_inliers;
  }
  EXPECT_LT(worst_rotation, 2e-4);  // undistortPoints iterates to about 5e-5
  EXPECT_LT(worst_direction, 1e-3);
  EXPECT_GE(inliers, 1450);  // of 1500 exact correspondences
  // The distortion matters: the same matches without it fit no single essential matrix.
  EXPECT_LE(inliers_ignoring, 1200);
}

TEST(TwoView, FewerThanFivePointsAreDegenerate) {
  TwoViewOptions options;
  options.min_confident_matches = 0;
  const auto pair = clean_pair(6);
  const std::vector<Match> four(pair.matches.begin(), pair.matches.begin() + 4);
  EXPECT_EQ(estimate_two_view(four, kitti_camera(), options).failure,
            MeasurementFailure::degenerate);
}

TEST(TwoView, RejectsOptionsOutOfRange) {
  for (const auto& change : std::vector<void (*)(TwoViewOptions&)>{
           [](TwoViewOptions& o) { o.ransac.prob = 1.0; },
           [](TwoViewOptions& o) { o.ransac.threshold_px = 0; },
           [](TwoViewOptions& o) { o.ransac.max_iterations = 0; },
           [](TwoViewOptions& o) { o.polish.widen_factor = 0.5; },
           [](TwoViewOptions& o) { o.stationary.fraction = 0; },
           [](TwoViewOptions& o) { o.stationary.tolerance_px = std::nan(""); },
           [](TwoViewOptions& o) { o.min_confidence = 2; },
           [](TwoViewOptions& o) { o.min_inliers = 0; }}) {
    TwoViewOptions options;
    change(options);
    EXPECT_THROW(options.validate(), InputError);
    EXPECT_THROW(estimate_two_view({}, kitti_camera(), options), InputError);
  }
  EXPECT_NO_THROW(TwoViewOptions{}.validate());
}

TEST(TwoView, RobustMethodsByName) {
  for (const std::string name : {"ransac", "magsac", "gc-ransac", "prosac"})
    EXPECT_EQ(to_string(parse_robust_method(name)), name);
  try {
    parse_robust_method("lmeds");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lmeds"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("ransac, magsac, gc-ransac, prosac"), std::string::npos);
  }
}

TEST(TwoView, UsacMethodsRecoverTheMotion) {
  for (const RobustMethod method :
       {RobustMethod::magsac, RobustMethod::gc_ransac, RobustMethod::prosac}) {
    std::mt19937 rng(5);
    const auto pair = make_pair(kitti_camera(), SceneSpec{150, 0.5, 0.3}, rng);
    TwoViewOptions options;
    options.ransac.method = method;
    const TwoViewResult result = estimate_two_view(pair.matches, kitti_camera(), options);
    ASSERT_TRUE(result.geometry) << to_string(method);
    EXPECT_LT(rotation_error(result.geometry->R, pair.b_from_a.R), kMaxRotationError);
    EXPECT_LT(direction_error(result.geometry->direction, pair.b_from_a.t), kMaxDirectionError);
  }
}

TEST(TwoView, ModelAndFailureNames) {
  EXPECT_EQ(to_string(GeometryModel::essential), "essential");
  EXPECT_EQ(to_string(GeometryModel::stationary), "stationary");
  EXPECT_EQ(to_string(MeasurementFailure::no_overlap), "no_overlap");
  EXPECT_EQ(to_string(MeasurementFailure::degenerate), "degenerate");
}

}  // namespace
}  // namespace matchloc
