#include "pose/relative_pose_polish.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/pose.h"
#include "synthetic_views.h"

namespace matchloc {
namespace {

using testing::direction_error;
using testing::rotation_error;

// Exact correspondences of a random motion in normalised coordinates.
Rays exact_rays(const RelativePose& truth, int count, std::mt19937& rng) {
  std::uniform_real_distribution<double> coordinate(-0.8, 0.8), depth(5, 60);
  Rays rays{Eigen::Matrix3Xd(3, count), Eigen::Matrix3Xd(3, count)};
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d x_a =
        Eigen::Vector3d(coordinate(rng), coordinate(rng) / 3, 1) * depth(rng);
    const Eigen::Vector3d x_b = truth.R * x_a + truth.t;
    rays.a.col(i) = x_a / x_a.z();
    rays.b.col(i) = x_b / x_b.z();
  }
  return rays;
}

RelativePose motion() {
  RelativePose truth;
  truth.R = rotation_about(Eigen::Vector3d(0.1, 1, 0.05), 0.3);
  truth.t = Eigen::Vector3d(0.2, 0.02, -1).normalized();
  return truth;
}

RelativePose perturbed(const RelativePose& pose) {
  RelativePose start = pose;
  start.R = rotation_about(Eigen::Vector3d(1, 2, 3), 0.02) * pose.R;
  start.t = (pose.t + Eigen::Vector3d(0.05, -0.03, 0.02)).normalized();
  return start;
}

TEST(SampsonDistances, ZeroOnTheEpipolarGeometryAndPixelsOffIt) {
  std::mt19937 rng(1);
  const RelativePose truth = motion();
  Rays rays = exact_rays(truth, 50, rng);
  const Eigen::Matrix3d E = essential_matrix(truth);
  EXPECT_LT(sampson_distances(E, rays).abs().maxCoeff(), 1e-12);
  // Moving b off its epipolar line by d: a Sampson distance of the order of d but below it, as
  // the error is shared between the two images.
  const Eigen::Vector3d line = E * rays.a.col(0);
  rays.b.col(0).head<2>() += 1e-3 * line.head<2>().normalized();
  EXPECT_GT(std::abs(sampson_distances(E, rays)[0]), 0.5e-3);
  EXPECT_LT(std::abs(sampson_distances(E, rays)[0]), 1e-3);
}

TEST(PolishRelativePose, ConvergesToTheTruthFromNearby) {
  std::mt19937 rng(2);
  const RelativePose truth = motion();
  const Rays rays = exact_rays(truth, 100, rng);
  const RelativePose start = perturbed(truth);
  const RelativePose refined = polish_relative_pose(start, rays, 1.0 / 700);
  EXPECT_LT(rotation_error(refined.R, truth.R), 1e-7);
  EXPECT_LT(direction_error(refined.t, truth.t), 1e-6);
  EXPECT_NEAR(refined.t.norm(), 1.0, 1e-12);
  EXPECT_NEAR((refined.R.transpose() * refined.R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
}

TEST(PolishRelativePose, OutliersAmongTheInliersBarelyPull) {
  std::mt19937 rng(3);
  const RelativePose truth = motion();
  Rays rays = exact_rays(truth, 100, rng);
  // A tenth of the correspondences 20 px (at f = 700) off.
  for (int i = 0; i < 100; i += 10) rays.b.col(i).head<2>() += Eigen::Vector2d(20.0 / 700, 0);
  const RelativePose robust = polish_relative_pose(perturbed(truth), rays, 1.0 / 700);
  // A loss scale far above every residual is plain least squares.
  const RelativePose plain = polish_relative_pose(perturbed(truth), rays, 1.0);
  EXPECT_LT(rotation_error(robust.R, truth.R), 0.2 * rotation_error(plain.R, truth.R));
  EXPECT_LT(direction_error(robust.t, truth.t), 0.2 * direction_error(plain.t, truth.t));
}

// Noisy correspondences (1 px at f = 700), where the Sampson distances do not vanish at the
// optimum, so that the derivative of their denominators counts (with exact ones it is multiplied
// by zero): the polish must end at a minimum, where no small step of the rotation or the
// direction lowers the cost by more than 1e-5 of it (measured: 1.5e-7; with that term's sign
// flipped, 1.1e-4).
TEST(PolishRelativePose, EndsAtAMinimumOfNoisyCorrespondences) {
  std::mt19937 rng(5);
  const RelativePose truth = motion();
  Rays rays = exact_rays(truth, 200, rng);
  std::normal_distribution<double> noise(0, 1.0 / 700);
  for (Eigen::Index i = 0; i < rays.size(); ++i) {
    rays.a.col(i).head<2>() += Eigen::Vector2d(noise(rng), noise(rng));
    rays.b.col(i).head<2>() += Eigen::Vector2d(noise(rng), noise(rng));
  }
  const double loss = 2.0 / 700;
  const RelativePose polished = polish_relative_pose(perturbed(truth), rays, loss);
  const double cost = robust_sampson_cost(polished, rays, loss);
  double lowest = cost;
  for (int axis = 0; axis < 3; ++axis) {
    for (double h : {-1e-4, -1e-5, 1e-5, 1e-4}) {
      RelativePose moved = polished;
      moved.R = rotation_about(Eigen::Vector3d::Unit(axis), h) * polished.R;
      lowest = std::min(lowest, robust_sampson_cost(moved, rays, loss));
      moved = polished;
      moved.t = (polished.t + h * Eigen::Vector3d::Unit(axis)).normalized();
      lowest = std::min(lowest, robust_sampson_cost(moved, rays, loss));
    }
  }
  EXPECT_LT((cost - lowest) / cost, 1e-5);
}

TEST(PolishRelativePose, LeavesTooFewCorrespondencesAlone) {
  std::mt19937 rng(4);
  const RelativePose truth = motion(), start = perturbed(truth);
  const RelativePose refined = polish_relative_pose(start, exact_rays(truth, 5, rng), 1.0 / 700);
  EXPECT_EQ(refined.R, start.R);
  EXPECT_EQ(refined.t, start.t);
}

}  // namespace
}  // namespace matchloc
