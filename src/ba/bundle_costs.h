// ba: the bundle adjustment's cost functions (Ceres autodiff functors), in a header of their own
// so that the tests can run Ceres's gradient checker on each. A pose is two parameter blocks:
// the rotation as an Eigen quaternion (x, y, z, w; EigenQuaternionManifold) and the
// translation, camera_from_world.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/pose.h"

namespace matchloc::ba_costs {

// The reprojection error in pixels of a world point in one frame. A point at or behind the
// camera makes the step that put it there fail, so that no point crosses to the wrong side.
struct Reprojection {
  Reprojection(const Eigen::Vector2d& observed, double focal_px)
      : observed(observed), focal_px(focal_px) {}
  template <typename T>
  bool operator()(const T* q, const T* t, const T* point, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(q);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(t), world(point);
    const Eigen::Matrix<T, 3, 1> p = rotation * world + translation;
    if (!(p.z() > T(1e-6))) return false;
    residual[0] = T(focal_px) * (p.x() / p.z() - T(observed.x()));
    residual[1] = T(focal_px) * (p.y() / p.z() - T(observed.y()));
    return true;
  }
  static ceres::CostFunction* create(const Eigen::Vector2d& observed, double focal_px) {
    return new ceres::AutoDiffCostFunction<Reprojection, 2, 4, 3, 3>(
        new Reprojection(observed, focal_px));
  }
  Eigen::Vector2d observed;
  double focal_px;
};

// The relative pose b_from_a of two frames against a prior, in sigmas: the rotation's angle
// vector, then the translation.
struct RelativePose {
  RelativePose(const Pose& prior, double rotation_sigma, double translation_sigma_m)
      : prior_rotation(prior.quaternion()),
        prior_translation(prior.t),
        rotation_sigma(rotation_sigma),
        translation_sigma_m(translation_sigma_m) {}
  template <typename T>
  bool operator()(const T* qa, const T* ta, const T* qb, const T* tb, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation_a(qa), rotation_b(qb);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation_a(ta), translation_b(tb);
    const Eigen::Quaternion<T> relative = rotation_b * rotation_a.conjugate();
    Eigen::Quaternion<T> error = prior_rotation.cast<T>().conjugate() * relative;
    if (error.w() < T(0)) error.coeffs() = -error.coeffs();  // the shorter way round
    const Eigen::Matrix<T, 3, 1> t = translation_b - relative * translation_a;
    for (int i = 0; i < 3; ++i) {
      residual[i] = T(2) * error.vec()[i] / T(rotation_sigma);
      residual[3 + i] = (t[i] - T(prior_translation[i])) / T(translation_sigma_m);
    }
    return true;
  }
  static ceres::CostFunction* create(const Pose& prior, double rotation_sigma,
                                     double translation_sigma_m) {
    return new ceres::AutoDiffCostFunction<RelativePose, 6, 4, 3, 4, 3>(
        new RelativePose(prior, rotation_sigma, translation_sigma_m));
  }
  Eigen::Quaterniond prior_rotation;
  Eigen::Vector3d prior_translation;
  double rotation_sigma, translation_sigma_m;
};

// The distance between two frames' centres against a prior length, in sigmas.
struct Length {
  Length(double length_m, double sigma_m) : length_m(length_m), sigma_m(sigma_m) {}
  template <typename T>
  bool operator()(const T* qa, const T* ta, const T* qb, const T* tb, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation_a(qa), rotation_b(qb);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation_a(ta), translation_b(tb);
    const Eigen::Matrix<T, 3, 1> baseline =
        rotation_a.conjugate() * translation_a - rotation_b.conjugate() * translation_b;
    // The small constant keeps the derivative finite where the centres meet.
    residual[0] = (sqrt(baseline.squaredNorm() + T(1e-12)) - T(length_m)) / T(sigma_m);
    return true;
  }
  static ceres::CostFunction* create(double length_m, double sigma_m) {
    return new ceres::AutoDiffCostFunction<Length, 1, 4, 3, 4, 3>(new Length(length_m, sigma_m));
  }
  double length_m, sigma_m;
};

}  // namespace matchloc::ba_costs
