// The refiner's loss: closed-form values (a rotation by a known angle gives that angle) and its
// gradient against central finite differences in double precision, also where |q . q_gt| = 1 and
// across the eps boundary of the linear extension of arccos.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "stage2/model/pose_loss.h"
#include "support/input_error.h"

namespace matchloc::stage2 {
namespace {

const torch::TensorOptions kDouble = torch::TensorOptions().dtype(torch::kFloat64);

// q of a rotation by `angle` about a unit axis, (w, x, y, z), as [1, 4] double.
torch::Tensor rotation_quaternion(double angle, const std::vector<double>& axis) {
  return torch::tensor({std::cos(angle / 2), std::sin(angle / 2) * axis[0],
                        std::sin(angle / 2) * axis[1], std::sin(angle / 2) * axis[2]},
                       kDouble)
      .view({1, 4});
}

// A quaternion q with q . (1, 0, 0, 0) = dot exactly (for the identity ground truth).
torch::Tensor quaternion_with_dot(double dot) {
  return torch::tensor({dot, std::sqrt(1 - dot * dot) * 0.6, std::sqrt(1 - dot * dot) * 0.8, 0.0},
                       kDouble)
      .view({1, 4});
}

// Largest difference between the autograd gradient of the total loss with respect to t and q
// and central differences with step h, relative to max(1, |gradient|).
double gradient_error(torch::Tensor t, torch::Tensor q, const torch::Tensor& t_gt,
                      const torch::Tensor& q_gt, const PoseLossOptions& options, double h) {
  t = t.clone().requires_grad_(true);
  q = q.clone().requires_grad_(true);
  pose_loss(t, q, t_gt, q_gt, options).total.backward();
  double worst = 0;
  for (torch::Tensor* input : {&t, &q}) {
    const torch::Tensor analytic = input->grad();
    EXPECT_TRUE(analytic.isfinite().all().item<bool>());
    torch::NoGradGuard no_grad;
    for (int64_t i = 0; i < input->numel(); ++i) {
      auto value = [&](double shift) {
        torch::Tensor moved = input->detach().clone();
        moved.view(-1)[i] += shift;
        return (input == &t ? pose_loss(moved, q, t_gt, q_gt, options)
                            : pose_loss(t, moved, t_gt, q_gt, options))
            .total.item<double>();
      };
      const double numeric = (value(h) - value(-h)) / (2 * h);
      const double exact = analytic.view(-1)[i].item<double>();
      worst = std::max(worst, std::abs(numeric - exact) / std::max(1.0, std::abs(exact)));
    }
  }
  return worst;
}

TEST(Stage2ModelLoss, ClosedFormValues) {
  const torch::Tensor identity = rotation_quaternion(0, {1, 0, 0});
  const torch::Tensor zero = torch::zeros({1, 3}, kDouble);
  PoseLossOptions options;
  options.beta = 2.0;
  for (double angle : {0.3, 1.0, 2.5, 3.1}) {
    const torch::Tensor q = rotation_quaternion(angle, {0, 0.6, 0.8});
    const PoseLoss loss = pose_loss(zero, q, zero, identity, options);
    EXPECT_NEAR(loss.rotation.item<double>(), angle, 1e-12) << angle;
    // -q is the same rotation.
    EXPECT_NEAR(pose_loss(zero, -q, zero, identity).rotation.item<double>(), angle, 1e-12);
    EXPECT_NEAR(loss.total.item<double>(), 2.0 * angle, 1e-12);
  }
  // Relative to a non-identity ground truth: the angle of q_gt^-1 q.
  const torch::Tensor q_gt = rotation_quaternion(0.4, {1, 0, 0});
  EXPECT_NEAR(
      pose_loss(zero, rotation_quaternion(1.1, {1, 0, 0}), zero, q_gt).rotation.item<double>(), 0.7,
      1e-12);
  // Translation: Euclidean norm, averaged over the batch.
  const torch::Tensor t = torch::tensor({{3.0, 4.0, 0.0}, {0.0, 0.0, 1.0}}, kDouble);
  const PoseLoss two =
      pose_loss(t, identity.expand({2, 4}), torch::zeros({2, 3}, kDouble), identity.expand({2, 4}));
  EXPECT_NEAR(two.translation.item<double>(), 3.0, 1e-15);
  // Relative: each error over max(|t_gt|, 1 m): 5 m off a 100 m pair and 1 m off a 0.5 m one.
  PoseLossOptions relative;
  relative.relative_translation = true;
  const torch::Tensor t_gt = torch::tensor({{3.0, 4.0, 100.0}, {0.0, 0.0, 0.5}}, kDouble);
  const torch::Tensor off = t_gt + torch::tensor({{0.0, 0.0, 5.0}, {0.0, 0.0, -1.0}}, kDouble);
  EXPECT_NEAR(pose_loss(off, identity.expand({2, 4}), t_gt, identity.expand({2, 4}), relative)
                  .translation.item<double>(),
              (5.0 / std::sqrt(9.0 + 16.0 + 10000.0) + 1.0) / 2, 1e-12);
  relative.relative_floor_m = 0;
  matchloc::testing::expect_input_error([&] { relative.validate(); }, {"relative_floor_m"});
  // q = q_gt: 2 (acos(a) - eps / sqrt(1 - a^2)), a = 1 - eps, the tangent's value at 1 (about
  // sqrt(2 eps), 1.4e-3 rad for the default eps), not 0.
  const double eps = PoseLossOptions().eps, a = 1 - eps;
  const double at_one = 2 * (std::acos(a) - eps / std::sqrt(1 - a * a));
  EXPECT_NEAR(at_one, std::sqrt(2 * eps), 1e-8);
  EXPECT_NEAR(two.rotation.item<double>(), at_one, 1e-12);
  EXPECT_NEAR(two.total.item<double>(), 3.0 + at_one, 1e-12);
  matchloc::testing::expect_input_error(
      [&] {
        pose_loss(t, identity, torch::zeros({2, 3}, kDouble), identity);
      },
      {"pose loss"});
}

TEST(Stage2ModelLoss, ArccosExtensionIsTangentAtTheBoundary) {
  const double eps = 1e-3, a = 1 - eps;
  auto at = [&](double x) {
    return extended_arccos(torch::tensor({x}, kDouble), eps).item<double>();
  };
  EXPECT_NEAR(at(a - 1e-9), std::acos(a - 1e-9), 1e-15);
  EXPECT_NEAR(at(a), std::acos(a), 1e-15);
  // Tangent: value at 1 = acos(a) - eps / sqrt(1 - a^2); slope = arccos'(a) on both sides.
  EXPECT_NEAR(at(1.0), std::acos(a) - eps / std::sqrt(1 - a * a), 1e-15);
  const double slope_in = (at(a) - at(a - 1e-7)) / 1e-7, slope_out = (at(a + 1e-7) - at(a)) / 1e-7;
  EXPECT_NEAR(slope_in, -1 / std::sqrt(1 - a * a), 1e-3);
  EXPECT_NEAR(slope_out, -1 / std::sqrt(1 - a * a), 1e-3);
  // Above the boundary the extension lies over arccos (which is concave there) and reaches
  // about sqrt(eps / 2) at 1.
  EXPECT_GT(at(1 - 0.5 * eps), std::acos(1 - 0.5 * eps));
  EXPECT_NEAR(at(1.0), std::sqrt(eps / 2), 1e-5);
  EXPECT_LT(at(1.0 + 1e-9), at(1.0));
}

TEST(Stage2ModelLoss, GradientMatchesFiniteDifferences) {
  torch::manual_seed(6);
  const torch::Tensor t_gt = torch::randn({1, 3}, kDouble);
  const torch::Tensor t = t_gt + torch::randn({1, 3}, kDouble);
  const torch::Tensor identity = rotation_quaternion(0, {1, 0, 0});
  PoseLossOptions options;
  options.beta = 1.5;
  options.eps = 1e-3;
  const double a = 1 - options.eps;
  // Generic rotations, batched.
  torch::Tensor q = torch::randn({4, 4}, kDouble), q_gt = torch::randn({4, 4}, kDouble);
  q = q / q.norm(2, 1, true);
  q_gt = q_gt / q_gt.norm(2, 1, true);
  EXPECT_LT(gradient_error(t.expand({4, 3}), q, t_gt.expand({4, 3}), q_gt, options, 1e-6), 1e-6);
  // |q . q_gt| = 1 exactly (q = q_gt and q = -q_gt), inside the linear piece, and on both sides
  // of (and at) the boundary 1 - eps.
  for (double dot : {1.0, -1.0, 1 - 0.5 * options.eps, a + 1e-5, a, a - 1e-5, -(a - 1e-5), 0.9}) {
    const torch::Tensor q_dot = quaternion_with_dot(dot);
    EXPECT_LT(gradient_error(t, q_dot, t_gt, identity, options, 1e-8), 1e-5) << dot;
  }
  // With the default eps the gradient at q = q_gt is finite and matches too.
  EXPECT_LT(gradient_error(t, identity, t_gt, identity, PoseLossOptions(), 1e-8), 1e-5);
  // The relative translation loss too.
  PoseLossOptions relative = options;
  relative.relative_translation = true;
  EXPECT_LT(gradient_error(t.expand({4, 3}), q, t_gt.expand({4, 3}), q_gt, relative, 1e-6), 1e-6);
}

}  // namespace
}  // namespace matchloc::stage2
