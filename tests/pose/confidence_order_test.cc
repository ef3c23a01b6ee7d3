// The robust estimates that use the matches' confidence (PROSAC, the best matches only): they
// recover a known pose from mostly wrong matches when the confidence ranks the right ones first,
// and fail when it ranks them last, so the order they follow is observable.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/error.h"
#include "pose/two_view.h"
#include "synthetic_views.h"

namespace matchloc {
namespace {

using testing::kitti_camera;
using testing::SceneSpec;

constexpr unsigned kSeeds = 10;

// 300 matches with 0.3 px noise, 80 % of them outliers: uniform sampling needs about 36000
// samples for the paper's confidence of 0.99999, and the estimators get kIterations. The
// confidences rank right matches above wrong ones with some overlap, as a ratio test does: right
// in [0.65, 1], wrong in [0.5, 0.75] (all confident). reversed: the same ranking upside down
// (1.5 - c, still in [0.5, 1]).
constexpr int kIterations = 100;
testing::SyntheticPair ranked_pair(unsigned seed, bool reversed) {
  std::mt19937 rng(seed);
  testing::SyntheticPair pair = testing::make_pair(kitti_camera(), SceneSpec{300, 0.3, 0.8}, rng);
  std::uniform_real_distribution<float> right(0.65f, 1.f), wrong(0.5f, 0.75f);
  for (std::size_t i = 0; i < pair.matches.size(); ++i) {
    const float c = pair.outlier[i] ? wrong(rng) : right(rng);
    pair.matches[i].confidence = reversed ? 1.5f - c : c;
  }
  return pair;
}

bool recovers(const testing::SyntheticPair& pair, const TwoViewResult& result) {
  return result.geometry && result.geometry->model == GeometryModel::essential &&
         testing::rotation_error(result.geometry->R, pair.b_from_a.R) <
             testing::kMaxRotationError &&
         testing::direction_error(result.geometry->direction, pair.b_from_a.t) <
             testing::kMaxDirectionError;
}

// Scenes of kSeeds recovered with the options, the confidences ranked right or reversed.
int recovered(const TwoViewOptions& options, bool reversed) {
  int count = 0;
  for (unsigned seed = 0; seed < kSeeds; ++seed) {
    const testing::SyntheticPair pair = ranked_pair(seed, reversed);
    count += recovers(pair, estimate_two_view(pair.matches, kitti_camera(), options));
  }
  return count;
}

TwoViewOptions with(RobustMethod method, int max_sample_matches) {
  TwoViewOptions options;
  options.ransac.method = method;
  options.ransac.max_sample_matches = max_sample_matches;
  options.ransac.max_iterations = kIterations;
  return options;
}

TEST(ConfidenceOrder, ProsacRecoversThePoseWhenTheRightMatchesRankFirst) {
  EXPECT_GE(recovered(with(RobustMethod::prosac, 0), false), 9);  // 10 of 10 measured
  // Sampling the wrong matches first leaves it worse than uniform sampling.
  EXPECT_LE(recovered(with(RobustMethod::prosac, 0), true), 2);  // 0 of 10 measured
}

TEST(ConfidenceOrder, TheBestMatchesAloneRecoverThePose) {
  // The best 60 are nearly all right; scored on all 300, the inliers are the right ones.
  for (const RobustMethod method : {RobustMethod::ransac, RobustMethod::prosac})
    EXPECT_GE(recovered(with(method, 60), false), 9) << to_string(method);  // 10 of 10 measured
  // Reversed, the best 60 are nearly all wrong.
  EXPECT_LE(recovered(with(RobustMethod::ransac, 60), true), 1);  // 0 of 10 measured
}

TEST(ConfidenceOrder, UniformSamplingMissesWhatTheOrderFinds) {
  // The baseline that makes the two tests above mean something: the paper's RANSAC on all the
  // matches with the same iterations, which ignores the confidence, fails on many scenes.
  EXPECT_LE(recovered(with(RobustMethod::ransac, 0), false), 7);  // 4 of 10 measured
}

TEST(ConfidenceOrder, InliersOfTheBestMatchesAreCountedOnAll) {
  // 150 exact correspondences, E from the best 20: every correspondence is an inlier, and the
  // indices name the caller's matches.
  std::mt19937 rng(3);
  testing::SyntheticPair pair = testing::make_pair(kitti_camera(), SceneSpec{}, rng);
  for (std::size_t i = 0; i < pair.matches.size(); ++i)
    pair.matches[i].confidence = 0.5f + 0.5f * static_cast<float>(i % 7) / 7;
  for (const RobustMethod method : {RobustMethod::ransac, RobustMethod::prosac}) {
    const TwoViewResult result = estimate_two_view(pair.matches, kitti_camera(), with(method, 20));
    ASSERT_TRUE(result.geometry) << to_string(method);
    EXPECT_GE(result.estimator_inliers, 148) << to_string(method);
    EXPECT_EQ(result.geometry->inliers.size(), 150u) << to_string(method);
    EXPECT_TRUE(std::is_sorted(result.geometry->inliers.begin(), result.geometry->inliers.end()));
    EXPECT_TRUE(recovers(pair, result)) << to_string(method);
  }
}

TEST(ConfidenceOrder, TheBestMatchesNeedAtLeastFive) {
  for (const int limit : {-1, 1, 4}) {
    RansacOptions options;
    options.max_sample_matches = limit;
    EXPECT_THROW(options.validate(), InputError) << limit;
  }
  for (const int limit : {0, 5, 300}) {
    RansacOptions options;
    options.max_sample_matches = limit;
    EXPECT_NO_THROW(options.validate()) << limit;
  }
}

}  // namespace
}  // namespace matchloc
