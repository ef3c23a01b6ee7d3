// The bundle adjustment's costs (ba/bundle_costs.h) against Ceres's gradient checker. Not built
// with the sanitizers: Eigen stops trusting malloc's alignment under AddressSanitizer and frees
// the checker's matrices, which Debian's uninstrumented Ceres allocated, as its own.
#include "ba/bundle_costs.h"

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <memory>

#include "core/pose.h"

namespace matchloc {
namespace {

// Ceres's numeric check of each cost's autodiff Jacobian, through the quaternion manifold. Its
// own verdict is relative to each entry, which fails entries that are zero up to round-off
// (1e-16 against 1e-15), so the tangent-space Jacobians are compared here with an absolute
// floor as well.
void expect_gradients_match(const ceres::CostFunction& cost, std::vector<double*> parameters,
                            const std::vector<const ceres::Manifold*>& manifolds) {
  ceres::NumericDiffOptions numeric;
  ceres::GradientChecker checker(&cost, &manifolds, numeric);
  ceres::GradientChecker::ProbeResults results;
  checker.Probe(parameters.data(), 1e-7, &results);
  ASSERT_TRUE(results.return_value);
  ASSERT_EQ(results.local_jacobians.size(), parameters.size());
  for (std::size_t block = 0; block < parameters.size(); ++block) {
    const ceres::Matrix& user = results.local_jacobians[block];
    const ceres::Matrix& numeric_jacobian = results.local_numeric_jacobians[block];
    const double scale = 1 + numeric_jacobian.cwiseAbs().maxCoeff();
    EXPECT_LT((user - numeric_jacobian).cwiseAbs().maxCoeff(), 1e-6 * scale)
        << "block " << block << "\nautodiff\n"
        << user << "\nnumeric\n"
        << numeric_jacobian;
  }
}

TEST(BundleCosts, PassCeresGradientChecker) {
  ceres::EigenQuaternionManifold quaternion;
  ceres::EuclideanManifold<3> euclidean;
  const Eigen::Quaterniond qa = Eigen::Quaterniond(0.9, 0.1, -0.2, 0.3).normalized();
  const Eigen::Quaterniond qb = Eigen::Quaterniond(0.8, -0.1, 0.25, 0.1).normalized();
  double a_q[4] = {qa.x(), qa.y(), qa.z(), qa.w()}, a_t[3] = {0.4, -0.2, 1.5};
  double b_q[4] = {qb.x(), qb.y(), qb.z(), qb.w()}, b_t[3] = {-1.0, 0.3, 9.0};
  double point[3] = {2.0, -1.0, 20.0};

  const std::unique_ptr<ceres::CostFunction> reprojection(
      ba_costs::Reprojection::create(Eigen::Vector2d(0.1, -0.05), 718.0));
  expect_gradients_match(*reprojection, {a_q, a_t, point}, {&quaternion, &euclidean, &euclidean});

  Pose prior;
  prior.R = rotation_about(Eigen::Vector3d(0.2, 1, 0.1).normalized(), 0.3);
  prior.t = Eigen::Vector3d(0.1, 0.0, -7.5);
  const std::unique_ptr<ceres::CostFunction> relative(
      ba_costs::RelativePose::create(prior, 0.1, 0.5));
  const std::unique_ptr<ceres::CostFunction> length(ba_costs::Length::create(8.0, 0.8));
  for (const ceres::CostFunction* cost : {relative.get(), length.get()})
    expect_gradients_match(*cost, {a_q, a_t, b_q, b_t},
                           {&quaternion, &euclidean, &quaternion, &euclidean});
}

}  // namespace
}  // namespace matchloc
