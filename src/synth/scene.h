// The procedural city and its ray caster. Geometry is analytic (ground plane, box buildings on a
// cell grid, box-shaped parked cars, poles and bins) and every texture is a function of world
// coordinates, band-limited by the pixel footprint, so that views agree and do not alias.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace matchloc::synth {

struct SurfaceSample {
  cv::Vec3f color;            // linear-ish radiance in [0, 1], RGB
  double depth = 0;           // the ray parameter at the hit, 0 when the ray sees the sky
  std::uint32_t surface = 0;  // identifies the object and face hit (0 = sky), for edge detection
};

// What the rays of one frame can reach: the city cells within kMaxDepth of the camera with their
// buildings and street objects, laid out for fast traversal.
class CityView {
 public:
  static constexpr double kMaxDepth = 250.0;  // metres of depth; beyond it the fog is the sky

  CityView(std::uint64_t seed, const Eigen::Vector2d& centre);

  // Follows the ray origin + t * direction (scene frame; direction need not be unit: with a
  // camera ray R * (x, y, 1) the parameter t is the camera depth). `footprint_per_depth` is the
  // size of a pixel on a fronto-parallel surface at depth 1 (1 / fx).
  SurfaceSample trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                      double footprint_per_depth) const;

  struct Box {
    Eigen::Vector3d lo, hi;
    std::uint8_t kind = 0;
    std::uint8_t along_axis = 0;  // the street direction (0 = x), for cars
    std::uint32_t id = 0;
  };
  // One building per 12 m lot; everything about it follows from the lot's hash.
  struct Building {
    std::uint64_t hash = 0;
    double height = 0, floor_height = 3, ground_floor = 4;
    double window_spacing = 3, window_width = 1.4, window_height = 1.6, sill = 0.9;
    bool brick = false, cornices = false, mullions = false;
    cv::Vec3f wall, trim, glass, sign;
  };
  struct Hit;

 private:
  struct Cell {
    float height = 0;            // building height, 0 for street cells
    float object_top = 0;        // the highest point of the cell's boxes
    std::uint32_t building = 0;  // index into buildings_ when height > 0
    std::uint32_t first_box = 0, box_count = 0;
  };
  const Cell* cell(std::int64_t kx, std::int64_t ky) const;
  Hit intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
  cv::Vec3f shade(const Hit& hit, const Eigen::Vector3d& point, double footprint) const;
  cv::Vec3f ground_color(const Eigen::Vector3d& point, double footprint) const;

  std::uint64_t seed_;
  std::int64_t origin_kx_ = 0, origin_ky_ = 0;
  int size_ = 0;
  std::vector<Cell> cells_;
  std::vector<Box> boxes_;
  std::vector<Building> buildings_;
};

// The sky (with clouds) seen along a unit direction in the scene frame; a function of the
// direction only, as for points at infinity.
cv::Vec3f sky_color(const Eigen::Vector3d& unit_direction);

}  // namespace matchloc::synth
