#include "pose/planar_motion.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

namespace matchloc {
namespace {

// Rows: the axes of a frame whose y is the road's normal (any x across it).
Eigen::Matrix3d road_frame(const Eigen::Vector3d& down) {
  const Eigen::Vector3d y = down.normalized();
  const Eigen::Vector3d x = y.unitOrthogonal();
  Eigen::Matrix3d frame;
  frame.row(0) = x;
  frame.row(1) = y;
  frame.row(2) = x.cross(y);
  return frame;
}

// In the road frame a planar motion's essential matrix is [[0, e0, 0], [e1, 0, e2], [0, e3, 0]]
// (R a rotation about y, t = (tx, 0, tz)): each correspondence is one linear equation in e.
Eigen::Matrix<double, 1, 4> planar_row(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return {b.x() * a.y(), b.y() * a.x(), b.y() * a.z(), b.z() * a.y()};
}

// The motion of e: e0 = -tz, e3 = tx, (e1, e2) = (tz c + tx s, tz s - tx c) for R's cosine c
// and sine s. Empty where e holds no translation.
std::optional<RelativePose> planar_pose(const Eigen::Vector4d& e, const Eigen::Matrix3d& frame) {
  const double tz = -e[0], tx = e[3];
  const double length = std::hypot(tx, tz);
  const Eigen::Vector2d cs(tz * e[1] - tx * e[2], tx * e[1] + tz * e[2]);
  if (!(length > 1e-12) || !(cs.norm() > 1e-12)) return std::nullopt;
  const Eigen::Vector2d unit = cs.normalized();
  Eigen::Matrix3d R_road;
  R_road << unit.x(), 0, unit.y(), 0, 1, 0, -unit.y(), 0, unit.x();
  RelativePose pose;
  pose.R = frame.transpose() * R_road * frame;
  pose.t = frame.transpose() * Eigen::Vector3d(tx, 0, tz) / length;
  return pose;
}

Eigen::Vector4d null_vector(const Eigen::Matrix<double, Eigen::Dynamic, 4>& rows) {
  const Eigen::JacobiSVD<Eigen::Matrix<double, Eigen::Dynamic, 4>> svd(rows, Eigen::ComputeFullV);
  return svd.matrixV().col(3);
}

Eigen::Array<bool, Eigen::Dynamic, 1> within(const RelativePose& pose, const Rays& rays,
                                             double threshold) {
  return sampson_distances(essential_matrix(pose), rays).abs() < threshold;
}

// Camera b's centre seen from a and the chord of circular motion, unit vectors in a; empty
// where the pose does not move the camera or the heading is along the road's normal.
struct ChordAndCentre {
  Eigen::Vector3d chord, centre;
};
std::optional<ChordAndCentre> chord_and_centre(const RelativePose& pose,
                                               const Eigen::Vector3d& down,
                                               const Eigen::Vector3d& heading) {
  const Eigen::Vector3d centre = -(pose.R.transpose() * pose.t);
  const Eigen::Vector3d normal = down.normalized();
  const Eigen::Vector3d forward = heading - normal * normal.dot(heading);
  if (!(centre.norm() > 0) || !(forward.norm() > 0)) return std::nullopt;
  const Eigen::AngleAxisd turn(pose.R.transpose());  // camera b's orientation in a
  const double yaw = turn.angle() * turn.axis().dot(normal);
  return ChordAndCentre{Eigen::AngleAxisd(yaw / 2, normal) * forward.normalized(),
                        centre.normalized()};
}

}  // namespace

std::optional<PlanarMotionFit> fit_planar_motion(const Rays& rays, const Eigen::Vector3d& down,
                                                 double threshold, int iterations,
                                                 std::uint32_t seed) {
  const Eigen::Index n = rays.size();
  if (n < 3) return std::nullopt;
  const Eigen::Matrix3d frame = road_frame(down);
  const Eigen::Matrix3Xd a = frame * rays.a, b = frame * rays.b;
  Eigen::Matrix<double, Eigen::Dynamic, 4> rows(n, 4);
  for (Eigen::Index i = 0; i < n; ++i) rows.row(i) = planar_row(a.col(i), b.col(i));

  std::mt19937 random(seed);
  std::uniform_int_distribution<Eigen::Index> draw(0, n - 1);
  std::optional<PlanarMotionFit> best;
  Eigen::Array<bool, Eigen::Dynamic, 1> best_inliers;
  for (int k = 0; k < iterations; ++k) {
    Eigen::Index s[3] = {draw(random), draw(random), draw(random)};
    if (s[0] == s[1] || s[0] == s[2] || s[1] == s[2]) continue;
    const std::optional<RelativePose> pose = planar_pose(null_vector(rows(s, Eigen::all)), frame);
    if (!pose) continue;
    const Eigen::Array<bool, Eigen::Dynamic, 1> inliers = within(*pose, rays, threshold);
    const int count = static_cast<int>(inliers.count());
    if (!best || count > best->inliers) {
      best = PlanarMotionFit{*pose, count};
      best_inliers = inliers;
    }
  }
  if (!best || best->inliers < 3) return best;
  // Refitted on all of its inliers, which a minimal sample's noise leaves out at the margin.
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < n; ++i)
    if (best_inliers[i]) kept.push_back(i);
  const std::optional<RelativePose> refit = planar_pose(null_vector(rows(kept, Eigen::all)), frame);
  if (refit) {
    const int count = static_cast<int>(within(*refit, rays, threshold).count());
    if (count >= best->inliers) best = PlanarMotionFit{*refit, count};
  }
  return best;
}

double chord_cosine(const RelativePose& pose, const Eigen::Vector3d& down,
                    const Eigen::Vector3d& heading) {
  const std::optional<ChordAndCentre> c = chord_and_centre(pose, down, heading);
  return c ? std::clamp(c->centre.dot(c->chord), -1.0, 1.0) : 0.0;
}

double circular_motion_deviation(const RelativePose& pose, const Eigen::Vector3d& down,
                                 const Eigen::Vector3d& heading) {
  const std::optional<ChordAndCentre> c = chord_and_centre(pose, down, heading);
  return c ? std::acos(std::min(std::abs(c->centre.dot(c->chord)), 1.0)) : 0.0;
}

}  // namespace matchloc
