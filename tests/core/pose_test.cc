#include "core/pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace matchloc {
namespace {

Pose random_pose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d axis(n(rng), n(rng), n(rng));
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  Pose pose;
  pose.R = rotation_about(axis, angle(rng));
  pose.t = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 5.0;
  return pose;
}

TEST(Pose, InverseComposesToIdentity) {
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    const Pose p = random_pose(rng);
    const Pose e = p * p.inverse();
    EXPECT_LT((e.R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_LT(e.t.norm(), 1e-12);
  }
}

TEST(Pose, CompositionMatchesMatrixProduct) {
  std::mt19937 rng(2);
  for (int i = 0; i < 100; ++i) {
    const Pose a = random_pose(rng), b = random_pose(rng);
    EXPECT_LT(((a * b).matrix() - a.matrix() * b.matrix()).norm(), 1e-12);
    const Eigen::Vector3d x(1.0, -2.0, 3.0);
    EXPECT_LT(((a * b) * x - a * (b * x)).norm(), 1e-12);
  }
}

TEST(Pose, QuaternionRoundTrip) {
  std::mt19937 rng(3);
  for (int i = 0; i < 100; ++i) {
    const Pose p = random_pose(rng);
    const Pose q = Pose::from_quaternion(p.quaternion(), p.t);
    EXPECT_LT((q.R - p.R).norm(), 1e-12);
  }
}

TEST(RotationAngle, MatchesConstructionAngleIncludingNearPi) {
  for (double angle : {0.0, 1e-9, 1e-4, 0.3, 1.5, 3.0, 3.14159, M_PI}) {
    const Eigen::Matrix3d R = rotation_about(Eigen::Vector3d(1, 2, 3), angle);
    EXPECT_NEAR(rotation_angle(R), angle, 1e-9) << angle;
  }
}

}  // namespace
}  // namespace matchloc
