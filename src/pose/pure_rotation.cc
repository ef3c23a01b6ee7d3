#include "pose/pure_rotation.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <random>

namespace matchloc {
namespace {

// The rotation R minimising sum |b_i - R a_i|^2 over unit vectors (Kabsch).
Eigen::Matrix3d kabsch(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) {
  const Eigen::Matrix3d H = b * a.transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) S(2, 2) = -1;
  return svd.matrixU() * S * svd.matrixV().transpose();
}

// Inlier flags: R a projected onto the image plane lands within tolerance of b.
Eigen::Array<bool, Eigen::Dynamic, 1> inliers_of(const Eigen::Matrix3d& R,
                                                 const Eigen::Matrix3Xd& rays_a,
                                                 const Eigen::Matrix3Xd& rays_b, double tolerance) {
  const Eigen::Matrix3Xd rotated = R * rays_a;
  Eigen::Array<bool, Eigen::Dynamic, 1> inlier(rays_a.cols());
  for (Eigen::Index i = 0; i < rays_a.cols(); ++i) {
    const double z = rotated(2, i);
    inlier[i] =
        z > 0 && (rotated.col(i).head<2>() / z - rays_b.col(i).head<2>()).norm() < tolerance;
  }
  return inlier;
}

Eigen::Matrix3Xd normalised_columns(const Eigen::Matrix3Xd& rays) {
  return rays.colwise().normalized();
}

}  // namespace

PureRotationFit fit_pure_rotation(const Eigen::Matrix3Xd& rays_a, const Eigen::Matrix3Xd& rays_b,
                                  double tolerance, int iterations) {
  PureRotationFit best;
  const Eigen::Index n = rays_a.cols();
  if (n < 2) return best;
  const Eigen::Matrix3Xd unit_a = normalised_columns(rays_a), unit_b = normalised_columns(rays_b);
  std::mt19937 rng(12345);
  std::uniform_int_distribution<Eigen::Index> pick(0, n - 1);
  Eigen::Array<bool, Eigen::Dynamic, 1> best_inliers;
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Index i = pick(rng), j = pick(rng);
    if (i == j) continue;
    Eigen::Matrix3Xd sample_a(3, 2), sample_b(3, 2);
    sample_a << unit_a.col(i), unit_a.col(j);
    sample_b << unit_b.col(i), unit_b.col(j);
    const Eigen::Matrix3d R = kabsch(sample_a, sample_b);
    const auto inliers = inliers_of(R, rays_a, rays_b, tolerance);
    const int count = static_cast<int>(inliers.count());
    if (count > best.inliers) {
      best = {R, count, {}};
      best_inliers = inliers;
    }
  }
  if (best.inliers < 2) return best;
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < n; ++i)
    if (best_inliers[i]) kept.push_back(i);
  const Eigen::Matrix3d refit = kabsch(unit_a(Eigen::all, kept), unit_b(Eigen::all, kept));
  const int refit_count = static_cast<int>(inliers_of(refit, rays_a, rays_b, tolerance).count());
  if (refit_count >= best.inliers) best = {refit, refit_count, {}};
  const auto inliers = inliers_of(best.R, rays_a, rays_b, tolerance);
  for (Eigen::Index i = 0; i < n; ++i)
    if (inliers[i]) best.inlier_indices.push_back(static_cast<int>(i));
  return best;
}

}  // namespace matchloc
