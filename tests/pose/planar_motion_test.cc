#include "pose/planar_motion.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/pose.h"

namespace matchloc {
namespace {

constexpr double kDegree = kPi / 180.0;

// A camera pitched 0.04 rad down, as the synthetic sequences mount theirs.
const Eigen::Vector3d kDown = Eigen::Vector3d(0, std::cos(0.04), std::sin(0.04));

// A car's turn by `yaw` about the road's normal, moving `length` along the chord (camera b's
// centre at yaw / 2 from the optical axis, flattened onto the road): b_from_a.
RelativePose circular_turn(double yaw, double length) {
  const Eigen::Vector3d forward = (Eigen::Vector3d::UnitZ() - kDown * kDown.z()).normalized();
  const Eigen::Vector3d centre = length * (Eigen::AngleAxisd(yaw / 2, kDown) * forward);
  RelativePose pose;
  pose.R = Eigen::AngleAxisd(yaw, kDown).toRotationMatrix().transpose();
  pose.t = -(pose.R * centre);
  return pose;
}

// Points 4-40 m ahead seen by both cameras, `noise` (normalised units) on b, and `outliers`
// rays of b pointing anywhere.
Rays observe(const RelativePose& pose, int points, int outliers, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> lateral(-1, 1), depth(4, 40);
  std::normal_distribution<double> jitter(0, noise);
  Rays rays{Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xd(3, 0)};
  while (rays.size() < points + outliers) {
    const double z = depth(rng);
    const Eigen::Vector3d X(lateral(rng) * z, 0.3 * lateral(rng) * z, z);
    const Eigen::Vector3d Y = pose.R * X + pose.t;
    if (Y.z() < 1) continue;
    Eigen::Vector3d b(Y.x() / Y.z() + jitter(rng), Y.y() / Y.z() + jitter(rng), 1);
    if (rays.size() >= points) b = Eigen::Vector3d(lateral(rng), 0.7 * lateral(rng), 1);
    rays.a.conservativeResize(3, rays.size() + 1);
    rays.b.conservativeResize(3, rays.b.cols() + 1);
    rays.a.col(rays.a.cols() - 1) = X / X.z();
    rays.b.col(rays.b.cols() - 1) = b;
  }
  return rays;
}

double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

TEST(PlanarMotion, RecoversATurnAmongOutliers) {
  const RelativePose truth = circular_turn(40 * kDegree, 1.0);
  const double threshold = 0.9 / 718;  // 0.9 px at KITTI's focal length
  const Rays rays = observe(truth, 100, 40, 0.3 / 718, 3);
  const auto fit = fit_planar_motion(rays, kDown, threshold, 200);
  ASSERT_TRUE(fit);
  EXPECT_LT(angle_between(fit->pose.R, truth.R), 0.3 * kDegree);
  // The sign of t is the caller's to decide.
  EXPECT_GT(std::abs(fit->pose.t.dot(truth.t)), std::cos(2 * kDegree));
  EXPECT_NEAR(fit->pose.t.norm(), 1.0, 1e-9);
  EXPECT_GE(fit->inliers, 90);
  EXPECT_LE(fit->inliers, 105);  // the outliers stay out, but for a chance few
}

TEST(PlanarMotion, ExactRaysAreAllInliers) {
  const RelativePose truth = circular_turn(-75 * kDegree, 1.0);
  const auto fit = fit_planar_motion(observe(truth, 30, 0, 0, 5), kDown, 1e-6, 20);
  ASSERT_TRUE(fit);
  EXPECT_EQ(fit->inliers, 30);
  EXPECT_LT(angle_between(fit->pose.R, truth.R), 1e-6);
}

TEST(PlanarMotion, TooFewRaysFitNothing) {
  const Rays two = observe(circular_turn(0.1, 1.0), 2, 0, 0, 1);
  EXPECT_FALSE(fit_planar_motion(two, kDown, 1e-3, 50));
}

TEST(PlanarMotion, CircularMotionDeviationMeasuresTheChord) {
  const Eigen::Vector3d heading = Eigen::Vector3d::UnitZ();
  EXPECT_LT(circular_motion_deviation(circular_turn(50 * kDegree, 3.0), kDown, heading), 1e-9);
  EXPECT_LT(circular_motion_deviation(circular_turn(0, 3.0), kDown, heading), 1e-9);
  RelativePose reversing = circular_turn(50 * kDegree, 3.0);
  reversing.t = -reversing.t;
  EXPECT_LT(circular_motion_deviation(reversing, kDown, heading), 1e-9);
  // The same turn with its centre straight ahead instead: half the turn off the chord.
  RelativePose ahead = circular_turn(50 * kDegree, 3.0);
  const Eigen::Vector3d forward = (heading - kDown * kDown.z()).normalized();
  ahead.t = -(ahead.R * forward);
  EXPECT_NEAR(circular_motion_deviation(ahead, kDown, heading), 25 * kDegree, 1e-9);
  // Sideways, as the five-point estimate misreads a turn: far from any car's motion.
  RelativePose sideways = circular_turn(4 * kDegree, 3.0);
  sideways.t = -(sideways.R * kDown.cross(forward));
  EXPECT_NEAR(circular_motion_deviation(sideways, kDown, heading), 88 * kDegree, 1e-9);
}

}  // namespace
}  // namespace matchloc
