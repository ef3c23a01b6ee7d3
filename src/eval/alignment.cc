#include "eval/alignment.h"

#include <Eigen/SVD>
#include <limits>
#include <stdexcept>

namespace matchloc::eval {
namespace {

std::vector<Eigen::Vector3d> positions(const std::vector<Pose>& poses) {
  std::vector<Eigen::Vector3d> result;
  result.reserve(poses.size());
  for (const Pose& pose : poses) result.push_back(pose.t);
  return result;
}

Eigen::Vector3d mean_of(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) sum += p;
  return sum / static_cast<double>(points.size());
}

}  // namespace

std::string to_string(Alignment alignment) {
  switch (alignment) {
    case Alignment::none:
      return "none";
    case Alignment::se3:
      return "SE(3)";
    case Alignment::sim3:
      return "Sim(3)";
  }
  return "unknown";
}

Pose Similarity::apply(const Pose& world_from_camera) const {
  Pose aligned;
  aligned.R = R * world_from_camera.R;
  aligned.t = R * (scale * world_from_camera.t) + t;
  return aligned;
}

std::vector<Pose> Similarity::apply(const std::vector<Pose>& world_from_camera) const {
  std::vector<Pose> aligned;
  aligned.reserve(world_from_camera.size());
  for (const Pose& pose : world_from_camera) aligned.push_back(apply(pose));
  return aligned;
}

std::optional<Similarity> umeyama(const std::vector<Eigen::Vector3d>& from,
                                  const std::vector<Eigen::Vector3d>& to, bool with_scale) {
  if (from.size() != to.size() || from.empty()) {
    throw std::invalid_argument("umeyama: needs two equally long, non-empty point sets");
  }
  const double n = static_cast<double>(from.size());
  const Eigen::Vector3d mean_from = mean_of(from), mean_to = mean_of(to);
  double variance_from = 0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector3d p = from[i] - mean_from;
    variance_from += p.squaredNorm();
    covariance += (to[i] - mean_to) * p.transpose();
  }
  variance_from /= n;
  covariance /= n;

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& d = svd.singularValues();
  const int significant = (d.array() > std::numeric_limits<double>::epsilon()).count();
  if (significant < 2) return std::nullopt;

  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
  Similarity result;
  result.R = svd.matrixU() * S * svd.matrixV().transpose();
  result.scale = with_scale ? (d.asDiagonal() * S).trace() / variance_from : 1.0;
  result.t = mean_to - result.scale * result.R * mean_from;
  return result;
}

std::optional<Similarity> align(const std::vector<Pose>& reference,
                                const std::vector<Pose>& estimate, Alignment alignment) {
  if (alignment == Alignment::none) return Similarity{};
  return umeyama(positions(estimate), positions(reference), alignment == Alignment::sim3);
}

}  // namespace matchloc::eval
