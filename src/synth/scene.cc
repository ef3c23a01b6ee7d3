#include "synth/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "synth/city.h"
#include "synth/noise.h"

namespace matchloc::synth {

using namespace city;

namespace {

enum Kind : std::uint8_t {
  kSky,
  kGround,
  kFacade,
  kCarBody,
  kCarCabin,
  kPole,
  kLamp,
  kBin,
  kSignal
};

constexpr double kInfinity = std::numeric_limits<double>::infinity();
const cv::Vec3f kHorizon(0.80f, 0.84f, 0.90f);  // the sky at the horizon, and the haze

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}
int period_row(std::int64_t k) {
  return static_cast<int>(k - floor_div(k, kCellsPerPeriod) * kCellsPerPeriod);
}
bool is_street_row(int row) { return row < kStreetCells || row > kCellsPerPeriod - kStreetCells; }
std::int64_t cell_index(double coordinate) {
  return static_cast<std::int64_t>(std::floor((coordinate + kCellOffset) / kCell));
}
// Which lot (along one axis) a building cell belongs to.
std::int64_t lot_key(std::int64_t k) {
  return floor_div(k, kCellsPerPeriod) * kLotsPerBlock + (period_row(k) - kStreetCells) / kLotCells;
}
// Signed distance from the nearest street centre line.
double street_offset(double coordinate) {
  return coordinate - kBlockPeriod * std::round(coordinate / kBlockPeriod);
}

cv::Vec3f mix(const cv::Vec3f& a, const cv::Vec3f& b, float t) { return a + (b - a) * t; }
float smoothstep(float lo, float hi, float x) { return smooth(clamp01((x - lo) / (hi - lo))); }

cv::Vec3f pick(const std::vector<cv::Vec3f>& palette, std::uint64_t h) {
  return palette[h % palette.size()];
}

using Building = CityView::Building;

Building building_at(std::uint64_t seed, std::int64_t kx, std::int64_t ky) {
  static const std::vector<cv::Vec3f> walls{
      {0.78f, 0.72f, 0.60f}, {0.70f, 0.52f, 0.36f}, {0.62f, 0.34f, 0.27f}, {0.66f, 0.66f, 0.64f},
      {0.86f, 0.84f, 0.78f}, {0.55f, 0.62f, 0.68f}, {0.74f, 0.46f, 0.32f}, {0.48f, 0.40f, 0.34f},
      {0.80f, 0.66f, 0.44f}, {0.58f, 0.60f, 0.52f}};
  static const std::vector<cv::Vec3f> trims{
      {0.92f, 0.90f, 0.86f}, {0.30f, 0.28f, 0.27f}, {0.75f, 0.72f, 0.66f}, {0.45f, 0.32f, 0.24f}};
  static const std::vector<cv::Vec3f> signs{{0.75f, 0.15f, 0.12f},
                                            {0.12f, 0.30f, 0.60f},
                                            {0.10f, 0.45f, 0.25f},
                                            {0.85f, 0.65f, 0.10f},
                                            {0.15f, 0.15f, 0.17f}};
  const std::int64_t bx = floor_div(kx, kCellsPerPeriod), by = floor_div(ky, kCellsPerPeriod);
  const int lx = (period_row(kx) - kStreetCells) / kLotCells;
  const int ly = (period_row(ky) - kStreetCells) / kLotCells;
  Building b;
  b.hash = hash_combine(seed, 0x6275696c64ULL, bx, by, lx, ly);
  Rng rng(b.hash);
  const int floors = 2 + static_cast<int>(rng.uniform() * 8);
  b.floor_height = rng.uniform(2.9, 3.6);
  b.ground_floor = b.floor_height + rng.uniform(0.5, 1.0);
  b.height = b.ground_floor + (floors - 1) * b.floor_height + 0.5;
  const int windows = std::max(2, static_cast<int>(12.0 / rng.uniform(2.2, 3.4)));
  b.window_spacing = 12.0 / windows;
  b.window_width = b.window_spacing * rng.uniform(0.38, 0.62);
  b.window_height = b.floor_height * rng.uniform(0.42, 0.6);
  b.sill = rng.uniform(0.75, 0.95);
  b.brick = rng.chance(0.35);
  b.cornices = rng.chance(0.6);
  b.mullions = rng.chance(0.5);
  const float tint = static_cast<float>(rng.uniform(0.88, 1.08));
  b.wall = pick(walls, mix64(b.hash + 1)) * tint;
  b.trim = pick(trims, mix64(b.hash + 2));
  b.glass = cv::Vec3f(0.10f, 0.13f, 0.17f) * static_cast<float>(rng.uniform(0.7, 1.4));
  b.sign = pick(signs, mix64(b.hash + 3));
  return b;
}

// Chunky glyphs on a shop sign: each 0.36 m letter is a random 3 x 4 pattern of strokes.
float sign_letters(double u, double v, double footprint, std::uint64_t hash) {
  if (footprint > 0.12) return 0.3f;  // too far to resolve strokes: their mean coverage
  const double letter = 0.36;
  const std::int64_t index = static_cast<std::int64_t>(std::floor(u / letter));
  const double lu = u - index * letter;
  if (unit(hash_combine(hash, index, 7)) < 0.2) return 0.0f;  // word spaces
  const int col = std::clamp(static_cast<int>((lu - 0.04) / 0.093), 0, 2);
  const int row = std::clamp(static_cast<int>(v / 0.1), 0, 3);
  const bool on = unit(hash_combine(hash, index, col * 4 + row)) < 0.55;
  if (!on) return 0.0f;
  return coverage(lu, 0.04 + col * 0.093, 0.04 + (col + 1) * 0.093, footprint) *
         coverage(v, row * 0.1, (row + 1) * 0.1, footprint);
}

cv::Vec3f window_color(const Building& b, double wu, double wv, double footprint,
                       std::uint64_t window_hash) {
  // wu, wv: position inside the window opening, from its lower left corner.
  const double frame = 0.07;
  cv::Vec3f glass = b.glass * static_cast<float>(0.7 + 0.8 * unit(window_hash));
  if (unit(mix64(window_hash + 1)) < 0.12) glass = cv::Vec3f(0.85f, 0.72f, 0.45f) * 0.75f;  // lit
  glass +=
      cv::Vec3f(0.05f, 0.06f, 0.08f) * static_cast<float>(wv / b.window_height);  // sky reflection
  if (unit(mix64(window_hash + 2)) < 0.35 && wu < b.window_width * 0.45)          // a drawn curtain
    glass = mix(glass, cv::Vec3f(0.72f, 0.68f, 0.6f), 0.7f);
  const float inside = coverage(wu, frame, b.window_width - frame, footprint) *
                       coverage(wv, frame, b.window_height - frame, footprint);
  float bars = 0;
  if (b.mullions) {
    bars = std::max(
        coverage(wu, b.window_width / 2 - 0.03, b.window_width / 2 + 0.03, footprint),
        coverage(wv, b.window_height * 0.66 - 0.03, b.window_height * 0.66 + 0.03, footprint));
  }
  return mix(b.trim, glass, inside * (1.0f - bars));
}

cv::Vec3f wall_color(const Building& b, double u, double v, double footprint) {
  const auto salt = static_cast<std::uint32_t>(b.hash);
  cv::Vec3f wall = b.wall * (1.0f + 0.3f * fractal_noise(u, v, 2.5, 9, footprint, salt, 0.7f));
  if (b.brick) {
    const double row = std::floor(v / 0.075);
    const double bu = u + (static_cast<std::int64_t>(row) % 2) * 0.12;
    const double column = std::floor(bu / 0.24);
    const float brick_fade = clamp01(static_cast<float>(0.24 / footprint - 2.0));
    const float shade =
        1.0f + 0.18f * brick_fade *
                   (static_cast<float>(unit(hash_combine(b.hash, static_cast<std::int64_t>(column),
                                                         static_cast<std::int64_t>(row)))) -
                    0.5f);
    const float mortar = 1.0f - periodic_coverage(v, 0.075, 0.012, 0.075, footprint) *
                                    periodic_coverage(bu, 0.24, 0.012, 0.24, footprint);
    wall = mix(wall * shade, cv::Vec3f(0.8f, 0.78f, 0.74f), 0.6f * mortar);
  }
  return wall;
}

// A facade at (u along the lot's frontage, v height), both in metres.
cv::Vec3f facade_color(const Building& b, double u, double v, double footprint) {
  cv::Vec3f color = wall_color(b, u, v, footprint);
  if (v > b.height - 0.5) return mix(color, b.trim, 0.8f);  // parapet
  if (v < 0.35) return color * 0.7f;                        // plinth
  if (v < b.ground_floor) {
    // Shop front: a sign band with lettering over two shop windows and a door.
    const double sign_lo = b.ground_floor - 1.0, sign_hi = b.ground_floor - 0.35;
    if (v > sign_lo && v < sign_hi && u > 0.8 && u < 11.2) {
      const float letters = sign_letters(u - 1.2, v - sign_lo - 0.12, footprint, b.hash);
      const float band =
          coverage(u, 0.8, 11.2, footprint) * coverage(v, sign_lo, sign_hi, footprint);
      return mix(color, mix(b.sign, cv::Vec3f(0.95f, 0.93f, 0.85f), letters), band);
    }
    const double opening_hi = sign_lo - 0.15;
    for (const auto& [lo, hi] : {std::pair{0.7, 5.2}, std::pair{6.8, 11.3}}) {
      if (u > lo && u < hi && v > 0.5 && v < opening_hi) {
        return mix(
            color,
            window_color(b, u - lo, v - 0.5, footprint, hash_combine(b.hash, lo > 1 ? 2 : 1)),
            coverage(u, lo, hi, footprint) * coverage(v, 0.5, opening_hi, footprint));
      }
    }
    if (u > 5.5 && u < 6.5 && v < opening_hi) {  // door
      return mix(color, cv::Vec3f(0.25f, 0.17f, 0.12f),
                 coverage(u, 5.5, 6.5, footprint) * coverage(v, 0.0, opening_hi, footprint));
    }
    return color;
  }
  const double above = v - b.ground_floor;
  const double floor = std::floor(above / b.floor_height);
  const double fv = above - floor * b.floor_height;
  if (b.cornices && fv < 0.2) color = mix(color, b.trim, 0.7f * coverage(fv, 0.0, 0.2, footprint));
  const double column = std::floor(u / b.window_spacing);
  const double fu = u - column * b.window_spacing - (b.window_spacing - b.window_width) / 2;
  if (fu > -0.1 && fu < b.window_width + 0.1 && fv > b.sill - 0.12 && fv < b.sill) {
    color = mix(color, b.trim * 1.05f,
                coverage(fu, -0.1, b.window_width + 0.1, footprint) *
                    coverage(fv, b.sill - 0.12, b.sill, footprint));
  }
  const double wv = fv - b.sill;
  if (fu > 0 && fu < b.window_width && wv > 0 && wv < b.window_height) {
    const std::uint64_t window_hash = hash_combine(b.hash, static_cast<std::int64_t>(column),
                                                   static_cast<std::int64_t>(floor) + 100);
    color = mix(
        color, window_color(b, fu, wv, footprint, window_hash),
        coverage(fu, 0, b.window_width, footprint) * coverage(wv, 0, b.window_height, footprint));
  }
  // Grime towards the ground, where a real street is darker.
  return color * (0.8f + 0.2f * smoothstep(0.0f, 2.5f, static_cast<float>(v)));
}

// Road markings of a street along `along` (the coordinate along it) with `across` the offset
// from its centre line; `cross` is the offset along the street from the nearest intersection.
float marking(double along, double across, double cross, double footprint) {
  if (std::abs(cross) < kStreetHalfWidth) return 0.0f;  // inside the intersection
  const double from_corner = std::abs(cross) - kStreetHalfWidth;
  if (from_corner > 1.0 && from_corner < 4.0 && std::abs(across) < kRoadHalfWidth - 0.3) {
    return periodic_coverage(across, 1.0, 0.0, 0.5, footprint) *
           coverage(from_corner, 1.0, 4.0, footprint);  // zebra crossing
  }
  if (from_corner < 4.5) return 0.0f;
  const float centre =
      coverage(across, -0.08, 0.08, footprint) * periodic_coverage(along, 9.0, 0.0, 3.0, footprint);
  const float edge =
      coverage(std::abs(across), kParkingInner - 0.06, kParkingInner + 0.06, footprint);
  return std::max(centre, edge);
}

using Box = CityView::Box;

Box make_box(int axis, double along_lo, double along_hi, double across_lo, double across_hi,
             double z_lo, double z_hi, Kind kind, std::uint64_t id) {
  Box box;
  const Eigen::Vector2d lo =
      axis == 0 ? Eigen::Vector2d(along_lo, across_lo) : Eigen::Vector2d(across_lo, along_lo);
  const Eigen::Vector2d hi =
      axis == 0 ? Eigen::Vector2d(along_hi, across_hi) : Eigen::Vector2d(across_hi, along_hi);
  box.lo = {lo.x(), lo.y(), z_lo};
  box.hi = {hi.x(), hi.y(), z_hi};
  box.kind = kind;
  box.along_axis = static_cast<std::uint8_t>(axis);
  box.id = static_cast<std::uint32_t>(id) | 1u;  // never 0, which is the sky
  return box;
}

// Street furniture of the cell (k_along, k_across) of a street running along `axis`, outside
// intersections: parked cars in 8 m slots, lamp posts and bins on the sidewalks. Objects
// spanning several cells are generated identically by each of them.
void add_street_objects(std::uint64_t seed, int axis, std::int64_t k_along, std::int64_t k_across,
                        std::vector<Box>& boxes) {
  const int row_along = period_row(k_along), row_across = period_row(k_across);
  const int side = row_across == 0 ? 0 : (row_across < kStreetCells ? 1 : -1);
  if (side == 0) return;
  const std::int64_t street = floor_div(k_across + kStreetCells - 1, kCellsPerPeriod);
  const std::int64_t segment = floor_div(k_along, kCellsPerPeriod);
  const double centre = kBlockPeriod * static_cast<double>(street);
  const double cell_along = kCell * static_cast<double>(k_along);  // the cell's centre
  const bool sidewalk = row_across == 2 || row_across == kCellsPerPeriod - 2;

  if (row_along >= 4 && row_along <= 15) {
    const int slot = (row_along - 4) / 2;
    const std::uint64_t h = hash_combine(seed, 0x636172ULL, axis, street, segment, side, slot);
    Rng rng(h);
    if (rng.chance(0.6)) {
      const double length = rng.uniform(3.9, 4.8), width = rng.uniform(1.72, 1.86);
      const double slot_start = kBlockPeriod * static_cast<double>(segment) + 14.0 + 8.0 * slot;
      const double mid = slot_start + 4.0 + rng.uniform(-0.5, 0.5) * (7.4 - length);
      const double lateral = centre + side * (5.25 + rng.uniform(-0.12, 0.12));
      const double top = rng.uniform(0.85, 1.0), roof = top + rng.uniform(0.42, 0.55);
      const double cabin = length * rng.uniform(0.48, 0.58);
      const double cabin_mid = mid + (rng.chance(0.5) ? 1.0 : -1.0) * length * 0.06;
      boxes.push_back(make_box(axis, mid - length / 2, mid + length / 2, lateral - width / 2,
                               lateral + width / 2, 0.22, top, kCarBody, h));
      boxes.push_back(make_box(axis, cabin_mid - cabin / 2, cabin_mid + cabin / 2,
                               lateral - width / 2 + 0.08, lateral + width / 2 - 0.08, top, roof,
                               kCarCabin, h + 2));
    }
  }
  if (!sidewalk) return;
  const std::uint64_t h = hash_combine(seed, 0x706f6c65ULL, axis, k_along, k_across);
  const bool lamp_cell = (side > 0 ? row_along - 5 : row_along - 7) % 5 == 0 &&
                         row_along >= kStreetCells && row_along <= kCellsPerPeriod - kStreetCells;
  if (lamp_cell && unit(h) < 0.9) {
    const double pole = centre + side * 7.3;
    boxes.push_back(make_box(axis, cell_along - 0.09, cell_along + 0.09, pole - 0.09, pole + 0.09,
                             0.0, 6.6, kPole, h));
    const double arm_lo = std::min(pole, centre + side * 6.05),
                 arm_hi = std::max(pole, centre + side * 6.05);
    boxes.push_back(make_box(axis, cell_along - 0.06, cell_along + 0.06, arm_lo, arm_hi, 6.42, 6.56,
                             kPole, h + 2));
    const double head_lo = std::min(centre + side * 6.05, centre + side * 6.75);
    const double head_hi = std::max(centre + side * 6.05, centre + side * 6.75);
    boxes.push_back(make_box(axis, cell_along - 0.22, cell_along + 0.22, head_lo, head_hi, 6.26,
                             6.46, kLamp, h + 4));
  } else if (unit(mix64(h)) < 0.15) {
    const double bin = centre + side * 8.9;
    boxes.push_back(make_box(axis, cell_along - 0.3, cell_along + 0.3, bin - 0.3, bin + 0.3, 0.0,
                             0.95, kBin, h + 6));
  }
}

// A traffic light on each corner of an intersection.
void add_corner_objects(std::uint64_t seed, std::int64_t kx, std::int64_t ky,
                        std::vector<Box>& boxes) {
  const int rx = period_row(kx), ry = period_row(ky);
  const auto corner = [](int row) { return row == 2 ? 1 : (row == kCellsPerPeriod - 2 ? -1 : 0); };
  const int sx = corner(rx), sy = corner(ry);
  if (sx == 0 || sy == 0) return;
  const double x =
      kBlockPeriod * static_cast<double>(floor_div(kx + kStreetCells - 1, kCellsPerPeriod)) +
      8.0 * sx;
  const double y =
      kBlockPeriod * static_cast<double>(floor_div(ky + kStreetCells - 1, kCellsPerPeriod)) +
      8.0 * sy;
  const std::uint64_t h = hash_combine(seed, 0x7369676eULL, kx, ky);
  boxes.push_back(make_box(0, x - 0.1, x + 0.1, y - 0.1, y + 0.1, 0.0, 3.7, kPole, h));
  boxes.push_back(make_box(0, x - 0.18, x + 0.18, y - 0.18, y + 0.18, 2.7, 3.65, kSignal, h + 2));
}

}  // namespace

struct CityView::Hit {
  double t = kInfinity;
  Kind kind = kSky;
  int axis = 2, sign = 1;  // the surface normal is sign * e_axis
  std::int64_t kx = 0, ky = 0;
  const Box* box = nullptr;
};

CityView::CityView(std::uint64_t seed, const Eigen::Vector2d& centre) : seed_(seed) {
  const int reach = static_cast<int>(std::ceil(kMaxDepth / kCell)) + 2;
  size_ = 2 * reach + 1;
  origin_kx_ = cell_index(centre.x()) - reach;
  origin_ky_ = cell_index(centre.y()) - reach;
  cells_.resize(static_cast<std::size_t>(size_) * size_);
  for (int iy = 0; iy < size_; ++iy) {
    for (int ix = 0; ix < size_; ++ix) {
      const std::int64_t kx = origin_kx_ + ix, ky = origin_ky_ + iy;
      Cell& c = cells_[static_cast<std::size_t>(iy) * size_ + ix];
      const bool street_x = is_street_row(period_row(ky)), street_y = is_street_row(period_row(kx));
      c.first_box = static_cast<std::uint32_t>(boxes_.size());
      if (!street_x && !street_y) {
        // The nine cells of a lot share its building.
        const Cell* left = ix > 0 && period_row(kx) % kLotCells != 0 ? &c - 1 : nullptr;
        const Cell* up = iy > 0 && period_row(ky) % kLotCells != 0 ? &c - size_ : nullptr;
        if (left != nullptr) {
          c.building = left->building;
        } else if (up != nullptr) {
          c.building = up->building;
        } else {
          c.building = static_cast<std::uint32_t>(buildings_.size());
          buildings_.push_back(building_at(seed, kx, ky));
        }
        c.height = static_cast<float>(buildings_[c.building].height);
      } else if (street_x && street_y) {
        add_corner_objects(seed, kx, ky, boxes_);
      } else if (street_x) {
        add_street_objects(seed, 0, kx, ky, boxes_);
      } else if (street_y) {
        add_street_objects(seed, 1, ky, kx, boxes_);
      }
      c.box_count = static_cast<std::uint32_t>(boxes_.size()) - c.first_box;
      for (std::uint32_t i = c.first_box; i < c.first_box + c.box_count; ++i)
        c.object_top = std::max(c.object_top, static_cast<float>(boxes_[i].hi.z()));
    }
  }
}

const CityView::Cell* CityView::cell(std::int64_t kx, std::int64_t ky) const {
  const std::int64_t ix = kx - origin_kx_, iy = ky - origin_ky_;
  if (ix < 0 || iy < 0 || ix >= size_ || iy >= size_) return nullptr;
  return &cells_[static_cast<std::size_t>(iy * size_ + ix)];
}

namespace {

// Slab test with the ray's precomputed inverse direction; on a hit, t is the entry distance and
// axis/sign the face entered.
bool ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& inverse, const Box& box, double& t,
             int& axis, int& sign) {
  double near = -kInfinity, far = kInfinity;
  for (int i = 0; i < 3; ++i) {
    double t1 = (box.lo[i] - o[i]) * inverse[i], t2 = (box.hi[i] - o[i]) * inverse[i];
    if (std::isnan(t1) || std::isnan(t2)) return false;  // parallel to the slab, on its face
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > near) {
      near = t1;
      axis = i;
      sign = inverse[i] > 0 ? -1 : 1;
    }
    far = std::min(far, t2);
    if (near > far) return false;
  }
  if (near <= 0) return false;
  t = near;
  return true;
}

}  // namespace

// Walks the cell grid along the ray (Amanatides & Woo): building cells stop it at their walls,
// street cells at their objects or the ground.
CityView::Hit CityView::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  Hit hit;
  std::int64_t kx = cell_index(o.x()), ky = cell_index(o.y());
  const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
  const auto boundary = [](std::int64_t k, int step) {
    return static_cast<double>(k + (step > 0 ? 1 : 0)) * kCell - kCellOffset;
  };
  double next_x = d.x() != 0 ? (boundary(kx, step_x) - o.x()) / d.x() : kInfinity;
  double next_y = d.y() != 0 ? (boundary(ky, step_y) - o.y()) / d.y() : kInfinity;
  const double delta_x = d.x() != 0 ? kCell / std::abs(d.x()) : kInfinity;
  const double delta_y = d.y() != 0 ? kCell / std::abs(d.y()) : kInfinity;
  const double ground = d.z() < 0 ? -o.z() / d.z() : kInfinity;
  const Eigen::Vector3d inverse = d.cwiseInverse();  // +-inf for an axis-parallel ray
  double enter = 0;
  int entered_axis = -1;
  while (enter < kMaxDepth) {
    const Cell* c = cell(kx, ky);
    if (c == nullptr) break;
    const double exit = std::min(next_x, next_y);
    const double z = o.z() + enter * d.z();
    if (c->height > 0) {
      if (z <= c->height && entered_axis >= 0) {
        hit.t = enter;
        hit.kind = kFacade;
        hit.axis = entered_axis;
        hit.sign = entered_axis == 0 ? -step_x : -step_y;
        hit.kx = kx;
        hit.ky = ky;
        return hit;
      }
    } else {
      // Boxes only where the ray is low enough to reach them in this cell.
      const bool low = std::min(z, o.z() + exit * d.z()) <= c->object_top;
      for (std::uint32_t i = c->first_box; low && i < c->first_box + c->box_count; ++i) {
        double t = 0;
        int axis = 0, sign = 1;
        // A box spanning several cells is hit in the cell holding the entry point.
        if (ray_box(o, inverse, boxes_[i], t, axis, sign) && t < hit.t && t >= enter - 1e-9 &&
            t <= exit + 1e-9) {
          hit.t = t;
          hit.kind = static_cast<Kind>(boxes_[i].kind);
          hit.axis = axis;
          hit.sign = sign;
          hit.box = &boxes_[i];
        }
      }
      if (ground < hit.t && ground <= exit) {
        hit = Hit{};
        hit.t = ground;
        hit.kind = kGround;
        return hit;
      }
      if (hit.box != nullptr) return hit;
    }
    if (d.z() > 0 && z > kMaxBuildingHeight) break;  // above every roof and climbing
    if (next_x < next_y) {
      kx += step_x;
      enter = next_x;
      next_x += delta_x;
      entered_axis = 0;
    } else {
      ky += step_y;
      enter = next_y;
      next_y += delta_y;
      entered_axis = 1;
    }
  }
  return Hit{};
}

cv::Vec3f sky_color(const Eigen::Vector3d& u) {
  const float elevation = static_cast<float>(u.z());
  const cv::Vec3f zenith(0.36f, 0.52f, 0.84f);
  cv::Vec3f sky = mix(kHorizon, zenith, smoothstep(0.0f, 0.6f, elevation));
  if (elevation > 0.01f) {
    // Clouds on a plane far above: a function of direction only.
    const double scale = 2.5 / (u.z() + 0.15);
    const float density = fractal_noise(u.x() * scale, u.y() * scale, 1.2, 6, 0.004, 0xc10dU);
    const float cloud = smoothstep(0.02f, 0.22f, density) * smoothstep(0.01f, 0.12f, elevation);
    sky = mix(sky, cv::Vec3f(0.95f, 0.95f, 0.96f), 0.85f * cloud);
  }
  return sky;
}

cv::Vec3f CityView::ground_color(const Eigen::Vector3d& p, double footprint) const {
  const double wx = street_offset(p.x()), wy = street_offset(p.y());
  const bool in_x_street = std::abs(wy) <= kStreetHalfWidth;
  const bool in_y_street = std::abs(wx) <= kStreetHalfWidth;
  const bool road = (in_x_street && std::abs(wy) < kRoadHalfWidth) ||
                    (in_y_street && std::abs(wx) < kRoadHalfWidth);
  const auto salt = static_cast<std::uint32_t>(seed_);
  cv::Vec3f color;
  if (road) {
    // Asphalt: patches, grain and a few repairs, then the markings.
    const float grain = fractal_noise(p.x(), p.y(), 3.0, 10, footprint, salt + 11, 0.75f);
    const float repair =
        smoothstep(0.16f, 0.2f, fractal_noise(p.x(), p.y(), 9.0, 2, 1.0, salt + 31));
    color = cv::Vec3f(0.30f, 0.30f, 0.31f) * (1.0f + 0.6f * grain) * (1.0f - 0.3f * repair);
    float paint = 0;
    if (in_x_street) paint = std::max(paint, marking(p.x(), wy, wx, footprint));
    if (in_y_street) paint = std::max(paint, marking(p.y(), wx, wy, footprint));
    if (paint > 0) {
      const float wear = 0.75f + 0.5f * fractal_noise(p.x(), p.y(), 0.5, 5, footprint, salt + 47);
      color = mix(color, cv::Vec3f(0.85f, 0.85f, 0.80f), paint * clamp01(wear));
    }
  } else {
    // Sidewalk: 0.5 m pavers of varying shade with dark joints, a kerb along the road.
    const double across = in_x_street && std::abs(wy) < std::abs(wx) ? std::abs(wy) : std::abs(wx);
    const double along = (in_x_street && std::abs(wy) < std::abs(wx)) ? p.x() : p.y();
    const float fade = clamp01(static_cast<float>(0.5 / footprint - 2.0));
    const float paver = 0.12f * fade *
                        (static_cast<float>(unit(
                             hash_combine(seed_, static_cast<std::int64_t>(std::floor(p.x() / 0.5)),
                                          static_cast<std::int64_t>(std::floor(p.y() / 0.5))))) -
                         0.5f);
    const float joints = 1.0f - periodic_coverage(p.x(), 0.5, 0.015, 0.5, footprint) *
                                    periodic_coverage(p.y(), 0.5, 0.015, 0.5, footprint);
    color = cv::Vec3f(0.55f, 0.54f, 0.51f) *
            (1.0f + paver + 0.3f * fractal_noise(p.x(), p.y(), 1.0, 8, footprint, salt + 53)) *
            (1.0f - 0.45f * joints);
    const float kerb = coverage(across, kRoadHalfWidth, kRoadHalfWidth + 0.3, footprint);
    const float kerb_joint = periodic_coverage(along, 1.0, 0.0, 0.02, footprint);
    color = mix(color, cv::Vec3f(0.68f, 0.67f, 0.64f) * (1.0f - 0.4f * kerb_joint), kerb);
    // Facades shade the sidewalk next to them.
    if (in_x_street != in_y_street)
      color *=
          0.75f + 0.25f * smoothstep(0.0f, 1.2f, static_cast<float>(kStreetHalfWidth - across));
  }
  // Cars shade the ground below them.
  if (const Cell* c = cell(cell_index(p.x()), cell_index(p.y()))) {
    for (std::uint32_t i = c->first_box; i < c->first_box + c->box_count; ++i) {
      const Box& b = boxes_[i];
      if (b.kind != kCarBody) continue;
      const double dx = std::max({b.lo.x() - p.x(), p.x() - b.hi.x(), 0.0});
      const double dy = std::max({b.lo.y() - p.y(), p.y() - b.hi.y(), 0.0});
      color *= 0.35f + 0.65f * smoothstep(0.0f, 0.4f, static_cast<float>(std::hypot(dx, dy)));
    }
  }
  return color;
}

namespace {

// Parked cars: painted body with wheels, door seams and lights; glass on the cabin.
cv::Vec3f car_color(const Box& box, const Eigen::Vector3d& p, int axis, double footprint,
                    Kind kind) {
  static const std::vector<cv::Vec3f> paints{
      {0.70f, 0.08f, 0.07f}, {0.10f, 0.18f, 0.45f}, {0.85f, 0.85f, 0.83f}, {0.06f, 0.06f, 0.07f},
      {0.55f, 0.56f, 0.58f}, {0.12f, 0.32f, 0.18f}, {0.75f, 0.60f, 0.25f}, {0.35f, 0.36f, 0.40f}};
  const std::uint64_t h = mix64(box.id & ~3u);
  const cv::Vec3f paint = pick(paints, h);
  const int along = box.along_axis, across = 1 - along;
  const double a = p[along] - 0.5 * (box.lo[along] + box.hi[along]);
  const double half = 0.5 * (box.hi[along] - box.lo[along]);
  const double z = p.z();
  const cv::Vec3f glass(0.07f, 0.08f, 0.10f);
  if (kind == kCarCabin) {
    if (axis == 2) return paint;
    const double lo = box.lo.z() + 0.06, hi = box.hi.z() - 0.07;
    float pane = coverage(z, lo, hi, footprint);
    if (axis == across)
      pane *= coverage(std::abs(a), -1.0, half - 0.12, footprint) *
              (1.0f - coverage(a, -0.05, 0.05, footprint));  // B pillar
    else
      pane *= coverage(std::abs(p[across] - 0.5 * (box.lo[across] + box.hi[across])), -1.0,
                       0.5 * (box.hi[across] - box.lo[across]) - 0.1, footprint);
    return mix(paint,
               glass + cv::Vec3f(0.1f, 0.1f, 0.12f) * static_cast<float>((z - lo) / (hi - lo)),
               pane);
  }
  cv::Vec3f color =
      paint * (1.0f + 0.1f * fractal_noise(p.x(), p.y() + z, 0.6, 4, footprint, 0xca7U));
  if (z < 0.42)
    color = mix(color, cv::Vec3f(0.08f, 0.08f, 0.08f), 0.8f * coverage(z, 0.0, 0.42, footprint));
  if (axis == across) {
    for (const double wheel : {-half + 0.8, half - 0.8}) {
      const double r = std::hypot(a - wheel, z - 0.33);
      color = mix(color, cv::Vec3f(0.04f, 0.04f, 0.04f), coverage(r, -1.0, 0.33, footprint));
      color = mix(color, cv::Vec3f(0.55f, 0.56f, 0.58f), coverage(r, 0.05, 0.18, footprint));
    }
    for (const double seam : {-0.35, 0.75})
      color *= 1.0f - 0.6f * coverage(a, seam - 0.012, seam + 0.012, footprint) *
                          coverage(z, 0.45, box.hi.z() - 0.05, footprint);
  } else if (axis == along) {
    const bool front = (a > 0) == ((h >> 9) % 2 == 0);
    const cv::Vec3f lamp = front ? cv::Vec3f(0.95f, 0.93f, 0.85f) : cv::Vec3f(0.8f, 0.08f, 0.06f);
    const double c = p[across] - 0.5 * (box.lo[across] + box.hi[across]);
    const double w = 0.5 * (box.hi[across] - box.lo[across]);
    const float lights = coverage(std::abs(c), w - 0.35, w - 0.08, footprint) *
                         coverage(z, box.hi.z() - 0.28, box.hi.z() - 0.1, footprint);
    const float plate = coverage(c, -0.26, 0.26, footprint) * coverage(z, 0.45, 0.57, footprint);
    color = mix(mix(color, lamp, lights), cv::Vec3f(0.9f, 0.9f, 0.85f), plate);
  }
  return color;
}

cv::Vec3f furniture_color(const Box& box, const Eigen::Vector3d& p, int axis, double footprint,
                          Kind kind) {
  const float noise = 0.15f * fractal_noise(p.x() + p.y(), p.z(), 0.5, 5, footprint, 0xf00U);
  switch (kind) {
    case kLamp:
      return cv::Vec3f(0.75f, 0.75f, 0.72f) * (1.0f + noise);
    case kBin: {
      const float ribs = periodic_coverage(p.z(), 0.16, 0.0, 0.04, footprint);
      return cv::Vec3f(0.16f, 0.30f, 0.20f) * (1.0f + noise - 0.35f * ribs);
    }
    case kSignal: {
      if (axis == 2) return cv::Vec3f(0.1f, 0.1f, 0.1f);
      const double mid = 0.5 * (box.lo.z() + box.hi.z());
      const int side = 1 - axis;
      const double c = p[side] - 0.5 * (box.lo[side] + box.hi[side]);
      cv::Vec3f color(0.08f, 0.08f, 0.09f);
      const cv::Vec3f lights[3] = {{0.9f, 0.1f, 0.05f}, {0.9f, 0.7f, 0.1f}, {0.1f, 0.8f, 0.3f}};
      for (int i = 0; i < 3; ++i) {
        const double r = std::hypot(c, p.z() - (mid + 0.3 * (1 - i)));
        color = mix(color, lights[i] * 0.6f, coverage(r, -1.0, 0.1, footprint));
      }
      return color;
    }
    default:
      return cv::Vec3f(0.33f, 0.34f, 0.36f) * (1.0f + noise);
  }
}

}  // namespace

cv::Vec3f CityView::shade(const Hit& hit, const Eigen::Vector3d& p, double footprint) const {
  // Lambertian light from a fixed sun plus sky light; no shadows.
  static const Eigen::Vector3d sun = Eigen::Vector3d(0.5, -0.35, 0.75).normalized();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  normal[hit.axis] = hit.sign;
  const float light = 0.5f + 0.5f * static_cast<float>(std::max(0.0, normal.dot(sun)));
  cv::Vec3f color;
  switch (hit.kind) {
    case kGround:
      color = ground_color(p, footprint);
      break;
    case kFacade: {
      const Building& b = buildings_[cell(hit.kx, hit.ky)->building];
      // u runs along the wall from the lot's corner, so windows line up with the lot.
      const int u_axis = 1 - hit.axis;
      const std::int64_t k = u_axis == 0 ? hit.kx : hit.ky;
      const double lot_start = kBlockPeriod * static_cast<double>(floor_div(k, kCellsPerPeriod)) +
                               kStreetHalfWidth +
                               kCell * kLotCells * ((period_row(k) - kStreetCells) / kLotCells);
      color = facade_color(b, p[u_axis] - lot_start, p.z(), footprint);
      break;
    }
    case kCarBody:
    case kCarCabin:
      color = car_color(*hit.box, p, hit.axis, footprint, hit.kind);
      break;
    default:
      color = furniture_color(*hit.box, p, hit.axis, footprint, hit.kind);
  }
  return color * light;
}

SurfaceSample CityView::trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                              double footprint_per_depth) const {
  const Eigen::Vector3d unit_direction = direction.normalized();
  const Hit hit = intersect(origin, direction);
  SurfaceSample sample;
  if (hit.kind == kSky) {
    sample.color = sky_color(unit_direction);
    return sample;
  }
  const Eigen::Vector3d point = origin + hit.t * direction;
  const double cosine = std::abs(unit_direction[hit.axis]);
  // Geometric mean of the footprint across and along the view direction on the surface.
  const double footprint = hit.t * footprint_per_depth / std::sqrt(std::max(cosine, 0.02));
  const cv::Vec3f color = shade(hit, point, footprint);
  // Haze that thickens with distance and reaches the horizon's colour at kMaxDepth.
  const double distance = hit.t * direction.norm();
  const double relative = distance / 140.0;
  const float haze = static_cast<float>(1.0 - std::exp(-relative * relative));
  sample.color = mix(color, kHorizon, haze);
  sample.depth = hit.t;
  // Surfaces differ between lots, objects and faces; the ground is one surface.
  const std::uint64_t id = hit.kind == kFacade
                               ? hash_combine(lot_key(hit.kx), lot_key(hit.ky), hit.axis)
                           : hit.box != nullptr ? hash_combine(hit.box->id, hit.axis * 2 + hit.sign)
                                                : 2;
  sample.surface = static_cast<std::uint32_t>(id) | 2u;
  return sample;
}

}  // namespace matchloc::synth
