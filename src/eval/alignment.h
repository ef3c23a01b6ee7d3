#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"

namespace matchloc::eval {

enum class Alignment { none, se3, sim3 };
std::string to_string(Alignment alignment);  // "none", "SE(3)", "Sim(3)"

// x -> scale * R * x + t, mapping the estimate's world onto the reference's.
struct Similarity {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1;

  // evo's order: scale the translation, then apply [R t]; the rotation stays as it was.
  Pose apply(const Pose& world_from_camera) const;
  std::vector<Pose> apply(const std::vector<Pose>& world_from_camera) const;
};

// Umeyama's least-squares alignment of positions `from` onto `to` (same length), as evo computes
// it; the scale is 1 unless with_scale. nullopt when the cross-covariance has fewer than two
// singular values above machine epsilon (identical or collinear positions), where evo fails.
std::optional<Similarity> umeyama(const std::vector<Eigen::Vector3d>& from,
                                  const std::vector<Eigen::Vector3d>& to, bool with_scale);

// The alignment of the estimate onto the reference from their positions (orientations are not
// used); identity for Alignment::none.
std::optional<Similarity> align(const std::vector<Pose>& reference,
                                const std::vector<Pose>& estimate, Alignment alignment);

}  // namespace matchloc::eval
