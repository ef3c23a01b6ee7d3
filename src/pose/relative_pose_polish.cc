#include "pose/relative_pose_polish.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <array>
#include <cmath>

namespace matchloc {
namespace {

using Vector5d = Eigen::Matrix<double, 5, 1>;
using TangentBasis = Eigen::Matrix<double, 3, 2>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Two unit vectors orthogonal to t: the directions t may move in on the unit sphere.
TangentBasis tangent_basis(const Eigen::Vector3d& t) {
  const Eigen::Vector3d helper =
      std::abs(t.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  TangentBasis B;
  B.col(0) = t.cross(helper).normalized();
  B.col(1) = t.cross(B.col(0));
  return B;
}

// The pose moved by delta: a rotation increment (first three) applied on the left and a step of
// t in its tangent plane (last two).
RelativePose retract(const RelativePose& pose, const TangentBasis& basis, const Vector5d& delta) {
  const Eigen::Vector3d w = delta.head<3>();
  RelativePose moved;
  moved.R = (w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix()
                          : Eigen::Matrix3d::Identity()) *
            pose.R;
  moved.t = (pose.t + basis * delta.tail<2>()).normalized();
  return moved;
}

// The derivatives of E = [t]x R along the five directions of retract().
std::array<Eigen::Matrix3d, 5> essential_derivatives(const RelativePose& pose,
                                                     const TangentBasis& basis) {
  std::array<Eigen::Matrix3d, 5> dE;
  const Eigen::Matrix3d t_cross = skew(pose.t);
  for (int k = 0; k < 3; ++k) dE[k] = t_cross * skew(Eigen::Vector3d::Unit(k)) * pose.R;
  for (int k = 0; k < 2; ++k) dE[3 + k] = skew(basis.col(k)) * pose.R;
  return dE;
}

// The parts of the Sampson distance r = e / sqrt(n) of every correspondence, with e = b' E a
// and n the squared norm of the first two entries of E a and of E' b; computed for all
// correspondences at once (column-wise), which keeps Debug builds fast too.
struct SampsonTerms {
  Eigen::Matrix3Xd Ea, Etb;
  Eigen::ArrayXd e, n;

  SampsonTerms(const Eigen::Matrix3d& E, const Rays& rays)
      : Ea(E * rays.a), Etb(E.transpose() * rays.b) {
    e = (rays.b.array() * Ea.array()).colwise().sum().transpose();
    n = (Ea.topRows<2>().array().square().colwise().sum() +
         Etb.topRows<2>().array().square().colwise().sum())
            .transpose();
  }

  // Zero where the epipolar lines are undefined (n = 0).
  Eigen::ArrayXd distances() const { return (n > 0).select(e / n.sqrt(), 0.0); }
};

struct Problem {
  const Rays& rays;
  double c2;  // squared Cauchy scale

  double cost(const Eigen::ArrayXd& r) const { return (c2 * (1.0 + r.square() / c2).log()).sum(); }

  // d(residual)/d(delta) along the five directions of retract().
  Eigen::MatrixXd jacobian(const RelativePose& pose, const TangentBasis& basis) const {
    const SampsonTerms s(essential_matrix(pose), rays);
    const Eigen::ArrayXd inv_sqrt_n = (s.n > 0).select(1.0 / s.n.sqrt(), 0.0);
    const std::array<Eigen::Matrix3d, 5> dE = essential_derivatives(pose, basis);
    Eigen::MatrixXd J(rays.size(), 5);
    for (int k = 0; k < 5; ++k) {
      const Eigen::Matrix3Xd dEa = dE[k] * rays.a, dEtb = dE[k].transpose() * rays.b;
      const Eigen::ArrayXd de = (rays.b.array() * dEa.array()).colwise().sum().transpose();
      const Eigen::ArrayXd dn =
          2 * ((s.Ea.topRows<2>().array() * dEa.topRows<2>().array()).colwise().sum() +
               (s.Etb.topRows<2>().array() * dEtb.topRows<2>().array()).colwise().sum())
                  .transpose();
      J.col(k) = (de * inv_sqrt_n - 0.5 * s.e * dn * inv_sqrt_n.cube()).matrix();
    }
    return J;
  }
};

}  // namespace

Eigen::Matrix3d essential_matrix(const RelativePose& pose) { return skew(pose.t) * pose.R; }

Eigen::ArrayXd sampson_distances(const Eigen::Matrix3d& E, const Rays& rays) {
  return SampsonTerms(E, rays).distances();
}

double robust_sampson_cost(const RelativePose& pose, const Rays& rays, double loss_scale) {
  const Problem problem{rays, loss_scale * loss_scale};
  return problem.cost(sampson_distances(essential_matrix(pose), rays));
}

RelativePose polish_relative_pose(const RelativePose& start, const Rays& rays, double loss_scale,
                                  int max_iterations) {
  // Five degrees of freedom need more than five correspondences to be refined at all.
  if (rays.size() <= 5) return start;
  const Problem problem{rays, loss_scale * loss_scale};

  RelativePose pose = start;
  Eigen::ArrayXd r = sampson_distances(essential_matrix(pose), rays);
  double cost = problem.cost(r);
  double lambda = 1e-4;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const TangentBasis basis = tangent_basis(pose.t);
    const Eigen::MatrixXd J = problem.jacobian(pose, basis);
    // Iteratively reweighted least squares for the Cauchy loss.
    const Eigen::ArrayXd weights = 1.0 / (1.0 + r.square() / problem.c2);
    const Eigen::MatrixXd weighted_J = J.array().colwise() * weights;
    const Eigen::Matrix<double, 5, 5> H = J.transpose() * weighted_J;
    const Vector5d g = weighted_J.transpose() * r.matrix();

    bool improved = false;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::Matrix<double, 5, 5> damped = H;
      damped.diagonal() *= 1.0 + lambda;
      const Vector5d delta = damped.partialPivLu().solve(-g);
      const RelativePose candidate = retract(pose, basis, delta);
      const Eigen::ArrayXd candidate_r = sampson_distances(essential_matrix(candidate), rays);
      const double candidate_cost = problem.cost(candidate_r);
      if (candidate_cost < cost) {
        improved = true;
        const bool converged = (cost - candidate_cost) < 1e-6 * cost || delta.norm() < 1e-9;
        pose = candidate;
        r = candidate_r;
        cost = candidate_cost;
        lambda = std::max(lambda / 10, 1e-10);
        if (converged) return pose;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return pose;
}

}  // namespace matchloc
