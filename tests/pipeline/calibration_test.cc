// The rotation between the camera's frame and the ground truth's (fit_reference_rotation), on
// rotations made by hand.
#include "pipeline/calibration.h"

#include <gtest/gtest.h>

#include <random>

#include "core/pose.h"

namespace matchloc {
namespace {

// 80 pairs of a car: yaws of up to 40 degrees about the vertical, with pitch and roll of up to
// 2 degrees, measured in the camera's frame with 0.01 degrees of noise; the truth the same
// rotations in the reference frame. Every tenth pair's measurement
// is wrong by 5 degrees.
std::vector<RotationPair> tilted_pairs(const Eigen::Vector3d& reference_from_camera) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> yaw(-0.7, 0.7), small(-0.035, 0.035);
  std::normal_distribution<double> noise(0, 0.01 * kPi / 180);
  const Eigen::Matrix3d C = rotation_from_vector(reference_from_camera);
  std::vector<RotationPair> pairs;
  for (int k = 0; k < 80; ++k) {
    const Eigen::Matrix3d R = rotation_about(Eigen::Vector3d::UnitY(), yaw(rng)) *
                              rotation_about(Eigen::Vector3d::UnitX(), small(rng)) *
                              rotation_about(Eigen::Vector3d::UnitZ(), small(rng));
    Eigen::Vector3d error(noise(rng), noise(rng), noise(rng));
    if (k % 10 == 0) error = Eigen::Vector3d(0.0, 0.0, 5 * kPi / 180);
    pairs.push_back({rotation_from_vector(error) * R, C * R * C.transpose()});
  }
  return pairs;
}

// The tilt of the yaw axis (about x and z) comes out within 0.01 degrees; the component about
// the yaw axis itself, which only the small pitches and rolls tell of, within 0.1.
void expect_fit(const Eigen::Vector3d& truth_deg) {
  const Eigen::Vector3d fitted = fit_reference_rotation(tilted_pairs(truth_deg * (kPi / 180)));
  const Eigen::Vector3d error_deg = fitted * (180 / kPi) - truth_deg;
  EXPECT_LT(std::abs(error_deg.x()), 0.01) << error_deg.transpose();
  EXPECT_LT(std::abs(error_deg.z()), 0.01) << error_deg.transpose();
  EXPECT_LT(std::abs(error_deg.y()), 0.1) << error_deg.transpose();
}

TEST(ReferenceRotation, RecoversTheTiltBetweenTheFramesDespiteWrongPairs) {
  expect_fit(Eigen::Vector3d(0.4, 0.0, 0.1));
  expect_fit(Eigen::Vector3d(-0.2, 0.05, 0.3));
  expect_fit(Eigen::Vector3d::Zero());  // the truth in the camera's own frame
  EXPECT_EQ(fit_reference_rotation({}), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace matchloc
