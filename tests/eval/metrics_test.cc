#include "eval/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "eval/alignment.h"
#include "eval/statistics.h"

namespace matchloc::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d random_axis(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

// Poses moving forward (camera z) by `step` metres per frame.
std::vector<Pose> straight_line(std::size_t n, double step) {
  std::vector<Pose> poses(n);
  for (std::size_t i = 0; i < n; ++i) poses[i].t = Eigen::Vector3d(0, 0, step * i);
  return poses;
}

TEST(RotationAngleEvo, MatchesTheAngleOverTheWholeRange) {
  std::mt19937 rng(11);
  for (const double angle : {0.0, 1e-9, 1e-4, 0.3, 1.0, 2.0, 3.0, kPi - 1e-7, kPi}) {
    for (int k = 0; k < 20; ++k) {
      const double measured = rotation_angle_evo(rotation_about(random_axis(rng), angle));
      EXPECT_NEAR(measured, angle, 1e-12 + 1e-9 * (angle > 3.1)) << "angle " << angle;
    }
  }
}

TEST(RotationAngleEvo, UsesTheMatrixAsStoredLikeSciPy) {
  // A rotation by 0.01 rad scaled by 1 + 1e-7, as in KITTI files with 9 decimals: the trace
  // formula sees an angle of ~4.3e-4 rad more, Markley's method (and SciPy 1.10.1) stays close.
  const Eigen::Matrix3d R = rotation_about(Eigen::Vector3d::UnitY(), 0.01) * (1 + 1e-7);
  EXPECT_NEAR(rotation_angle_evo(R), 0.01, 1e-9);
  EXPECT_GT(std::abs(std::acos((R.trace() - 1) / 2) - 0.01), 1e-5);
}

TEST(Statistics, PopulationStdAndMedianOfEvenCount) {
  const ErrorStats s = compute_statistics({4, 1, 3, 2});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // divides by n, not n - 1
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.sse, 30);
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.max, 4);
  EXPECT_EQ(compute_statistics({5, 1, 9}).median, 5);
  EXPECT_THROW(compute_statistics({}), std::invalid_argument);
}

TEST(Umeyama, RecoversASimilarity) {
  std::mt19937 rng(12);
  std::normal_distribution<double> normal(0.0, 10.0);
  for (int trial = 0; trial < 20; ++trial) {
    Similarity truth;
    truth.R = rotation_about(random_axis(rng), 2.5);
    truth.t = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    truth.scale = 0.1 + trial;
    std::vector<Eigen::Vector3d> from, to;
    for (int i = 0; i < 30; ++i) {
      from.emplace_back(normal(rng), normal(rng), normal(rng));
      to.push_back(truth.scale * truth.R * from.back() + truth.t);
    }
    const auto sim3 = umeyama(from, to, true);
    ASSERT_TRUE(sim3.has_value());
    EXPECT_LT((sim3->R - truth.R).norm(), 1e-12);
    EXPECT_LT((sim3->t - truth.t).norm(), 1e-9 * (1 + truth.t.norm()));
    EXPECT_NEAR(sim3->scale, truth.scale, 1e-12 * truth.scale);
    const auto se3 = umeyama(from, to, false);
    ASSERT_TRUE(se3.has_value());
    EXPECT_EQ(se3->scale, 1.0);
    EXPECT_LT((se3->R - truth.R).norm(), 1e-12);  // the rotation does not depend on the scale
  }
}

TEST(Umeyama, NeverReturnsAReflection) {
  std::mt19937 rng(13);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::Vector3d> from, to;
  for (int i = 0; i < 20; ++i) {
    from.emplace_back(normal(rng), normal(rng), normal(rng));
    to.push_back(Eigen::Vector3d(-from.back().x(), from.back().y(), from.back().z()));
  }
  const auto result = umeyama(from, to, true);
  ASSERT_TRUE(result.has_value());
  EXPECT_NEAR(result->R.determinant(), 1.0, 1e-12);
}

TEST(Umeyama, DegeneratePositionsGiveNoAlignment) {
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {0, 0, 1}, {0, 0, 2}, {0, 0, 3}};
  EXPECT_FALSE(umeyama(line, line, true).has_value());
  const std::vector<Eigen::Vector3d> same(5, Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(umeyama(same, same, false).has_value());
  const std::vector<Eigen::Vector3d> plane = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  EXPECT_TRUE(umeyama(plane, plane, true).has_value());  // rank 2 is enough
}

TEST(Similarity, ScalesTranslationsAndKeepsRotationsOrthonormal) {
  Similarity sim;
  sim.R = rotation_about(Eigen::Vector3d::UnitZ(), kPi / 2);
  sim.t = Eigen::Vector3d(1, 0, 0);
  sim.scale = 2;
  Pose pose;
  pose.R = rotation_about(Eigen::Vector3d::UnitX(), 0.3);
  pose.t = Eigen::Vector3d(1, 0, 0);
  const Pose aligned = sim.apply(pose);
  EXPECT_LT((aligned.t - Eigen::Vector3d(1, 2, 0)).norm(), 1e-15);
  EXPECT_LT((aligned.R - sim.R * pose.R).norm(), 1e-15);
}

TEST(Ape, RelationsOnAKnownOffset) {
  std::vector<Pose> reference(3), estimate(3);
  for (std::size_t i = 0; i < 3; ++i) {
    reference[i].t = Eigen::Vector3d(i, 0, 0);
    estimate[i].t = reference[i].t + Eigen::Vector3d(0, 3, 4);
    estimate[i].R = rotation_about(Eigen::Vector3d::UnitY(), 0.2);
  }
  for (double e : ape_errors(reference, estimate, PoseRelation::translation_part)) {
    EXPECT_NEAR(e, 5.0, 1e-14);
  }
  for (double e : ape_errors(reference, estimate, PoseRelation::rotation_angle_deg)) {
    EXPECT_NEAR(e, 0.2 * 180 / kPi, 1e-12);
  }
  // ||E - I||_F of E = [R^T, R^T (t_Q - t_P)] is sqrt(||R^T - I||_F^2 + 25).
  const double rotation_part = (estimate[0].R.transpose() - Eigen::Matrix3d::Identity()).norm();
  for (double e : ape_errors(reference, estimate, PoseRelation::full_transformation)) {
    EXPECT_NEAR(e, std::hypot(rotation_part, 5.0), 1e-12);
  }
  EXPECT_THROW(ape_errors(reference, {}, PoseRelation::translation_part), std::invalid_argument);
}

TEST(RpePairs, InFrames) {
  const std::vector<Pose> poses = straight_line(10, 1.0);
  RpeOptions options;
  options.delta = 3;
  EXPECT_EQ(rpe_pairs(poses, options), (std::vector<IndexPair>{{0, 3}, {3, 6}, {6, 9}}));
  options.all_pairs = true;
  const std::vector<IndexPair> all = rpe_pairs(poses, options);
  ASSERT_EQ(all.size(), 7u);
  EXPECT_EQ(all.front(), IndexPair(0, 3));
  EXPECT_EQ(all.back(), IndexPair(6, 9));
}

TEST(RpePairs, InMetres) {
  // Steps of 1 m, then a stop (three identical positions), then steps of 1 m.
  std::vector<Pose> poses = straight_line(5, 1.0);
  for (int k = 0; k < 2; ++k) poses.push_back(poses.back());
  for (int k = 1; k <= 4; ++k)
    poses.push_back(Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 4 + k)});
  RpeOptions options;
  options.unit = DeltaUnit::metres;
  options.delta = 2.5;
  // The walked length reaches 2.5 m at indices 3, 8 (3 + 2 + stop) and never again.
  EXPECT_EQ(rpe_pairs(poses, options), (std::vector<IndexPair>{{3, 8}}));
  options.all_pairs = true;
  options.delta = 2;
  const std::vector<IndexPair> all = rpe_pairs(poses, options);
  // From index 3 (z = 3), 2 m further is z = 5: the first pose there is index 7, not 8 or 9.
  EXPECT_NE(std::find(all.begin(), all.end(), IndexPair(3, 7)), all.end());
  EXPECT_NE(std::find(all.begin(), all.end(), IndexPair(4, 8)), all.end());
  for (const auto& [i, j] : all) {
    EXPECT_NEAR(poses[j].t.z() - poses[i].t.z(), 2.0, 0.2) << i << ", " << j;
  }
  // The last index starting a pair is 8 (z = 6, reaching z = 8).
  EXPECT_EQ(all.back(), IndexPair(8, 10));
}

TEST(RpePairs, BadDeltas) {
  RpeOptions options;
  options.delta = 1.5;
  EXPECT_THROW(rpe_pairs(straight_line(3, 1), options), InputError);
  options.delta = 0;
  EXPECT_THROW(rpe_pairs(straight_line(3, 1), options), InputError);
  options.unit = DeltaUnit::metres;
  options.delta = -1;
  EXPECT_THROW(rpe_pairs(straight_line(3, 1), options), InputError);
  EXPECT_THROW(parse_delta_unit("km"), InputError);
  EXPECT_THROW(parse_pose_relation("rotation_part"), InputError);
}

TEST(Rpe, ScaleErrorShowsInTranslationOnly) {
  const std::vector<Pose> reference = straight_line(6, 2.0);
  const std::vector<Pose> estimate = straight_line(6, 1.5);
  const std::vector<IndexPair> pairs = rpe_pairs(estimate, RpeOptions{});
  for (double e : rpe_errors(reference, estimate, pairs, PoseRelation::translation_part)) {
    EXPECT_NEAR(e, 0.5, 1e-14);
  }
  for (double e : rpe_errors(reference, estimate, pairs, PoseRelation::rotation_angle_deg)) {
    EXPECT_EQ(e, 0.0);
  }
}

// Forward motion of 10 m per frame; the prediction's every relative motion has a pure yaw error
// of 0.1 rad and a 1 m sideways translation error. With
// E = inv(P_hat_rel) P_rel = [R_hat^T, R_hat^T (t - t_hat)], R_r = 0.1 rad and R_t = |t - t_hat| =
// 1 m exactly; the other order (P_rel inv(P_hat_rel)) would give |t - R_hat^T t_hat| = 2.0 m.
std::vector<Pose> with_relative_error(const std::vector<Pose>& truth, double yaw,
                                      const Eigen::Vector3d& offset) {
  std::vector<Pose> predicted = {truth.front()};
  for (std::size_t i = 0; i + 1 < truth.size(); ++i) {
    Pose motion = truth[i + 1].inverse() * truth[i];  // camera_{i+1} from camera_i
    motion.R = rotation_about(Eigen::Vector3d::UnitY(), yaw) * motion.R;
    motion.t += offset;
    predicted.push_back(predicted.back() * motion.inverse());
  }
  return predicted;
}

TEST(ChallengeMetric, HandCheckedYawAndOffset) {
  const std::vector<Pose> truth = straight_line(8, 10.0);
  const ChallengeErrors errors =
      challenge_errors(truth, with_relative_error(truth, 0.1, Eigen::Vector3d(1, 0, 0)));
  EXPECT_EQ(errors.pairs, 7u);
  EXPECT_NEAR(errors.rotation_rad, 0.1, 1e-12);
  EXPECT_NEAR(errors.translation_m, 1.0, 1e-12);
  const ChallengeErrors exact = challenge_errors(truth, truth);
  EXPECT_EQ(exact.rotation_rad, 0.0);
  EXPECT_EQ(exact.translation_m, 0.0);
  EXPECT_THROW(challenge_errors({truth[0]}, {truth[0]}), std::invalid_argument);
}

TEST(ChallengeMetric, DoesNotDependOnTheWorldFrameOfTheEstimate) {
  const std::vector<Pose> truth = straight_line(5, 3.0);
  std::vector<Pose> predicted = with_relative_error(truth, 0.05, Eigen::Vector3d(0, 0.5, 0));
  const ChallengeErrors before = challenge_errors(truth, predicted);
  const Pose world_change{rotation_about(Eigen::Vector3d(1, 2, 3), 1.0), Eigen::Vector3d(5, 6, 7)};
  for (Pose& pose : predicted) pose = world_change * pose;
  const ChallengeErrors after = challenge_errors(truth, predicted);
  EXPECT_NEAR(after.rotation_rad, before.rotation_rad, 1e-12);
  EXPECT_NEAR(after.translation_m, before.translation_m, 1e-12);
  EXPECT_NEAR(before.rotation_rad, 0.05, 1e-12);
  EXPECT_NEAR(before.translation_m, 0.5, 1e-12);
}

}  // namespace
}  // namespace matchloc::eval
