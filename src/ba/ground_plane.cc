#include "ba/ground_plane.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"
#include "core/median.h"
#include "core/pose.h"

namespace matchloc {
namespace {

double degrees_to_radians(double deg) { return deg * kPi / 180.0; }

struct Plane {
  Eigen::Vector3d normal;  // unit, towards the road
  double distance = 0;     // normal . X for X on the plane
};

// The plane through three points, its normal oriented along `down`; nothing when degenerate.
std::optional<Plane> plane_through(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                   const Eigen::Vector3d& r, const Eigen::Vector3d& down) {
  Eigen::Vector3d n = (q - p).cross(r - p);
  if (!(n.norm() > 1e-12)) return std::nullopt;
  n.normalize();
  if (n.dot(down) < 0) n = -n;
  return Plane{n, n.dot(p)};
}

// Candidates beyond the plane, farther down than its tolerance: a road has nothing under it, so
// a plane with points below it is a car's roof or a wall's ledge.
int points_below(const Plane& plane, const std::vector<Eigen::Vector3d>& points, double tolerance) {
  int below = 0;
  for (const Eigen::Vector3d& p : points)
    if (plane.normal.dot(p) > plane.distance * (1 + 2 * tolerance)) ++below;
  return below;
}

std::vector<int> inliers_of(const Plane& plane, const std::vector<Eigen::Vector3d>& points,
                            double tolerance) {
  std::vector<int> in;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::abs(plane.normal.dot(points[i]) - plane.distance) <= tolerance * plane.distance)
      in.push_back(static_cast<int>(i));
  }
  return in;
}

// Least squares: the plane through the centroid normal to the direction of least spread.
Plane fit_least_squares(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& in,
                        const Eigen::Vector3d& down) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i : in) centroid += points[static_cast<std::size_t>(i)];
  centroid /= static_cast<double>(in.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (int i : in) {
    const Eigen::Vector3d d = points[static_cast<std::size_t>(i)] - centroid;
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  Eigen::Vector3d n = eigen.eigenvectors().col(0);  // smallest eigenvalue first
  if (n.dot(down) < 0) n = -n;
  return Plane{n, n.dot(centroid)};
}

}  // namespace

void GroundPlaneOptions::validate() const {
  if (!(min_depression_deg >= 0 && min_depression_deg < 90))
    throw InputError("ground.min_depression_deg", "must be in [0, 90)");
  if (!(max_normal_deviation_deg > 0 && max_normal_deviation_deg < 90))
    throw InputError("ground.max_normal_deviation_deg", "must be in (0, 90)");
  if (!(inlier_tolerance > 0 && inlier_tolerance < 1))
    throw InputError("ground.inlier_tolerance", "must be in (0, 1)");
  if (min_inliers < 3) throw InputError("ground.min_inliers", "must be at least 3");
  if (weak_min_inliers < 3 || weak_min_inliers > min_inliers)
    throw InputError("ground.weak_min_inliers", "must be at least 3 and at most min_inliers");
  if (!(max_below_fraction >= 0))
    throw InputError("ground.max_below_fraction", "must not be negative");
  if (!(max_standard_error > 0)) throw InputError("ground.max_standard_error", "must be positive");
  if (iterations < 1) throw InputError("ground.iterations", "must be at least 1");
  triangulation.validate();
}

Eigen::Vector3d travel_direction(const MeasuredGeometry& geometry) {
  // t = -R c for camera b's centre c in camera a.
  return -(geometry.R.transpose() * geometry.direction);
}

Eigen::Vector3d level_with_travel(const std::vector<Eigen::Vector3d>& travel,
                                  const Eigen::Vector3d& down, double max_deviation_deg) {
  const Eigen::Vector3d d = down.normalized();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::vector<double> elevations;  // of each direction above the plane normal to `down`
  for (const Eigen::Vector3d& c : travel) {
    if (!(c.norm() > 1e-9)) continue;
    const Eigen::Vector3d u = c.normalized();
    sum += sum.dot(u) < 0 ? -u : u;  // reversing is travel along the same line
    elevations.push_back(-std::asin(std::clamp(u.dot(d), -1.0, 1.0)));
  }
  const Eigen::Vector3d forward = sum - sum.dot(d) * d;  // the mean direction, levelled
  if (!(forward.norm() > 1e-9)) return d;
  // The median elevation, and only about the lateral axis. A pair that barely moved (rolling to
  // a stop) has a direction off by degrees, which moves a mean; and the plane that holds all
  // the directions is free to roll about them while the car drives nearly straight (2-9 degrees
  // in a test, for one such direction). On KITTI 07, over the window's directions, that plane gave
  // R_t 0.32-0.33 m and this 0.34-0.36.
  const double e = median_of(elevations);
  if (std::abs(e) > degrees_to_radians(max_deviation_deg)) return d;
  // A tilt within twice the median's own standard error (1.4826 MAD / sqrt n) is noise: a
  // calibrated normal stays as it is. Three directions at least, for a spread to judge by.
  if (elevations.size() < 3) return d;
  std::vector<double> deviations;
  for (const double x : elevations) deviations.push_back(std::abs(x - e));
  const double standard_error =
      1.4826 * median_of(deviations) / std::sqrt(static_cast<double>(elevations.size()));
  if (std::abs(e) <= 2 * standard_error) return d;
  // Travel at elevation e is cos(e) forward - sin(e) down (down points to the road): n is
  // perpendicular to it in their plane.
  return (std::cos(e) * d + std::sin(e) * forward.normalized()).normalized();
}

std::optional<GroundPlaneFit> fit_ground_plane(const std::vector<Match>& matches,
                                               const MeasuredGeometry& geometry,
                                               const Camera& camera, const CameraMount& mount,
                                               const GroundPlaneOptions& options) {
  options.validate();
  mount.validate("camera mount");
  const Eigen::Vector3d down = mount.down.normalized();
  const double min_sin = std::sin(degrees_to_radians(options.min_depression_deg));
  std::vector<Eigen::Vector3d> points;
  for (const TriangulatedMatch& t :
       triangulate_inliers(matches, geometry, camera, options.triangulation)) {
    if (t.point.normalized().dot(down) >= min_sin) points.push_back(t.point);
  }
  if (points.size() < 3) return std::nullopt;

  const double cos_max = std::cos(degrees_to_radians(options.max_normal_deviation_deg));
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  std::vector<int> best;
  const bool fixed = !options.fit_normal;
  const double tolerance = options.inlier_tolerance;
  for (int it = 0; it < options.iterations; ++it) {
    const std::size_t i = pick(rng), j = pick(rng), k = pick(rng);
    if (!fixed && (i == j || j == k || i == k)) continue;
    // One point fixes a plane of known normal; three any other.
    const std::optional<Plane> plane = fixed
                                           ? std::optional<Plane>(Plane{down, down.dot(points[i])})
                                           : plane_through(points[i], points[j], points[k], down);
    if (!plane || plane->normal.dot(down) < cos_max || !(plane->distance > 0)) continue;
    std::vector<int> in = inliers_of(*plane, points, tolerance);
    if (in.size() <= best.size()) continue;
    const int below = points_below(*plane, points, tolerance);
    if (below > options.max_below_fraction * static_cast<double>(in.size())) continue;
    best = std::move(in);
  }
  GroundPlaneFit fit;
  fit.candidates = static_cast<int>(points.size());
  if (best.size() < 3) return fit;

  // Least squares on the inliers (the median height for a known normal), once re-selected.
  const auto refit = [&](const std::vector<int>& in) {
    if (!fixed) return fit_least_squares(points, in, down);
    std::vector<double> h;
    for (int i : in) h.push_back(down.dot(points[static_cast<std::size_t>(i)]));
    std::sort(h.begin(), h.end());
    return Plane{down, h[h.size() / 2]};
  };
  Plane plane = refit(best);
  const std::vector<int> again = inliers_of(plane, points, tolerance);
  if (again.size() >= 3) {
    best = again;
    plane = refit(best);
  }
  double sum_sq = 0;
  for (int i : best) {
    const double r = plane.normal.dot(points[static_cast<std::size_t>(i)]) - plane.distance;
    sum_sq += r * r;
  }
  const double n = static_cast<double>(best.size());
  const double dof = n - (fixed ? 1 : 3);
  const double sigma = dof > 0 ? std::sqrt(sum_sq / dof) : 0;
  fit.normal = plane.normal;
  fit.distance = plane.distance;
  fit.inliers = static_cast<int>(best.size());
  fit.standard_error = plane.distance > 0 ? sigma / std::sqrt(n) / plane.distance : 1;
  fit.scale = plane.distance > 0 ? mount.height_m / plane.distance : 0;
  const bool plausible = plane.distance > 0 && plane.normal.dot(down) >= cos_max;
  fit.confident = plausible && fit.inliers >= options.min_inliers &&
                  fit.standard_error <= options.max_standard_error;
  fit.weak = plausible && !fit.confident && fit.inliers >= options.weak_min_inliers;
  return fit;
}

}  // namespace matchloc
