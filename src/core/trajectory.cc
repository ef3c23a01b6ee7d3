#include "core/trajectory.h"

namespace matchloc {

std::vector<Pose> compose_relative(const std::vector<Pose>& next_from_prev) {
  std::vector<Pose> world_from_camera{Pose::identity()};
  world_from_camera.reserve(next_from_prev.size() + 1);
  for (const Pose& rel : next_from_prev) {
    world_from_camera.push_back(world_from_camera.back() * rel.inverse());
  }
  return world_from_camera;
}

std::vector<Pose> relative_motions(const std::vector<Pose>& world_from_camera) {
  std::vector<Pose> rel;
  for (std::size_t i = 1; i < world_from_camera.size(); ++i) {
    rel.push_back(world_from_camera[i].inverse() * world_from_camera[i - 1]);
  }
  return rel;
}

}  // namespace matchloc
