// Test support: a street seen by a few cameras on a car, with exact tracks, for the bundle
// adjustment's tests and the pipeline's.
#pragma once

#include <random>
#include <vector>

#include "core/camera.h"
#include "core/pose.h"
#include "matching/matcher.h"
#include "support/cameras.h"

namespace matchloc::testing {

// A street seen by `frames` cameras 8 m apart along z, turning slightly: points 5-60 m ahead of
// the first, each projected exactly (plus `noise_px`) into every frame that has it in front and
// in the image. Pair k's matches carry the point's id as both feature indices, so the tracks
// are exact.
struct Scene {
  Camera camera = kitti_camera();
  std::vector<Pose> camera_from_world;
  std::vector<Eigen::Vector3d> points;
  std::vector<std::vector<Match>> matches;
  std::vector<std::vector<int>> inliers;
};

inline Scene street(std::size_t frames, double noise_px) {
  Scene scene;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lateral(-15, 15), height(-4, 1.6), ahead(5, 60);
  std::normal_distribution<double> noise(0, noise_px);
  for (std::size_t f = 0; f < frames; ++f) {
    const Eigen::Matrix3d R = rotation_about(Eigen::Vector3d::UnitY(), 0.02 * f);
    const Eigen::Vector3d centre(0.3 * f, 0.0, 8.0 * f);
    scene.camera_from_world.push_back({R, -R * centre});
  }
  for (int i = 0; i < 400; ++i)
    scene.points.emplace_back(lateral(rng), height(rng), 8.0 * frames + ahead(rng) - 40);
  const Camera& c = scene.camera;
  const auto project = [&](const Pose& pose, const Eigen::Vector3d& X, cv::Point2f& pixel) {
    const Eigen::Vector3d p = pose * X;
    if (p.z() < 1) return false;
    pixel = cv::Point2f(static_cast<float>(c.fx * p.x() / p.z() + c.cx + noise(rng)),
                        static_cast<float>(c.fy * p.y() / p.z() + c.cy + noise(rng)));
    return pixel.x >= 0 && pixel.y >= 0 && pixel.x < c.width && pixel.y < c.height;
  };
  for (std::size_t k = 0; k + 1 < frames; ++k) {
    scene.matches.emplace_back();
    scene.inliers.emplace_back();
    for (std::size_t i = 0; i < scene.points.size(); ++i) {
      Match m;
      if (!project(scene.camera_from_world[k], scene.points[i], m.a) ||
          !project(scene.camera_from_world[k + 1], scene.points[i], m.b))
        continue;
      m.index_a = m.index_b = static_cast<int>(i);
      scene.inliers.back().push_back(static_cast<int>(scene.matches.back().size()));
      scene.matches.back().push_back(m);
    }
  }
  return scene;
}

}  // namespace matchloc::testing
