#include "eval/relative_pose_auc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace matchloc::eval {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

// Worked by hand with SuperGlue's pose_auc: errors [0, 1, 2, 3, inf] after the (0, 0) point,
// recall [0, .25, .5, .75, 1]; up to 5 the trapezoids give .125 + .375 + .625, and the flat
// piece from 3 to 5 at .75 gives 1.5: 2.625 / 5.
TEST(PoseAuc, MatchesSuperGlueOnAWorkedExample) {
  const std::vector<double> areas = pose_auc({3, kInf, 1, 2}, {5, 2, 0.5});
  ASSERT_EQ(areas.size(), 3u);
  EXPECT_NEAR(areas[0], 2.625 / 5, 1e-15);
  // An error equal to the threshold is not counted (searchsorted, side left): .125 + .25.
  EXPECT_NEAR(areas[1], 0.375 / 2, 1e-15);
  // Below the smallest error: the first trapezoid's part up to 0.5, i.e. 0 recall.
  EXPECT_NEAR(areas[2], 0.0, 1e-15);
}

TEST(PoseAuc, IsOneForPerfectAndZeroForFailedPairs) {
  EXPECT_EQ(pose_auc({0, 0, 0}, {5})[0], 1.0);
  EXPECT_EQ(pose_auc({kInf, kInf}, {5})[0], 0.0);
  // One perfect pair of two: half the recall from the start.
  EXPECT_NEAR(pose_auc({0, kInf}, {10})[0], 0.5, 1e-15);
}

TEST(PoseAuc, GrowsWithTheThresholdAndFallsWithTheErrors) {
  const std::vector<double> errors = {0.3, 1.7, 4.2, 8.8, 12.5, 30, kInf};
  const std::vector<double> areas = pose_auc(errors, {5, 10, 20});
  EXPECT_LT(areas[0], areas[1]);
  EXPECT_LT(areas[1], areas[2]);
  std::vector<double> worse = errors;
  worse[1] += 1;
  EXPECT_LT(pose_auc(worse, {5})[0], areas[0]);
}

TEST(PoseAuc, RejectsWhatHasNoArea) {
  EXPECT_THROW(pose_auc({}, {5}), std::invalid_argument);
  EXPECT_THROW(pose_auc({1, std::nan("")}, {5}), std::invalid_argument);
  EXPECT_THROW(pose_auc({-1}, {5}), std::invalid_argument);
  EXPECT_THROW(pose_auc({1}, {0}), std::invalid_argument);
  EXPECT_THROW(pose_auc({1}, {kInf}), std::invalid_argument);
}

Pose truth_pose() {
  Pose truth;
  truth.R = rotation_about(Eigen::Vector3d(0.2, 1, 0.1).normalized(), 0.3);
  truth.t = Eigen::Vector3d(0.5, -0.1, 2.0);
  return truth;
}

TEST(RelativePoseError, MeasuresRotationAndDirectionInDegrees) {
  const Pose truth = truth_pose();
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
  const Eigen::Matrix3d R = truth.R * rotation_about(axis, 3 * kRadiansPerDegree);
  // The direction turned by 4 degrees about an axis normal to it, and scaled: only the
  // direction counts.
  const Eigen::Vector3d normal = truth.t.cross(Eigen::Vector3d::UnitX()).normalized();
  const Eigen::Vector3d t = 7.0 * (rotation_about(normal, 4 * kRadiansPerDegree) * truth.t);
  const RelativePoseError error = relative_pose_error(R, t, truth);
  EXPECT_NEAR(error.rotation_deg, 3, 1e-9);
  EXPECT_NEAR(error.translation_deg, 4, 1e-9);
  EXPECT_NEAR(error.max_deg(), 4, 1e-9);
}

TEST(RelativePoseError, FoldsTheSignOfTheTranslationLikeSuperGlue) {
  const Pose truth = truth_pose();
  const Eigen::Vector3d normal = truth.t.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d t = -(rotation_about(normal, 2 * kRadiansPerDegree) * truth.t);
  const RelativePoseError error = relative_pose_error(truth.R, t, truth);
  EXPECT_NEAR(error.rotation_deg, 0, 1e-9);
  EXPECT_NEAR(error.translation_deg, 2, 1e-9);  // 178 degrees folded to 2
}

TEST(RelativePoseError, HandlesMissingTranslations) {
  Pose still = truth_pose();
  still.t.setZero();
  EXPECT_EQ(relative_pose_error(still.R, Eigen::Vector3d(1, 0, 0), still).translation_deg, 0);
  const Pose truth = truth_pose();
  EXPECT_EQ(relative_pose_error(truth.R, Eigen::Vector3d::Zero(), truth).translation_deg, 180);
  EXPECT_THROW(relative_pose_error(truth.R, Eigen::Vector3d(std::nan(""), 0, 1), truth),
               std::invalid_argument);
}

}  // namespace
}  // namespace matchloc::eval
