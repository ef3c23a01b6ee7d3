#include "synth/path.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "synth/city.h"
#include "synth/noise.h"

namespace matchloc::synth {
namespace {

double heading_of(const Eigen::Vector2d& direction) {
  return std::atan2(direction.y(), direction.x());
}

Eigen::Vector2d right_of(const Eigen::Vector2d& d) { return {d.y(), -d.x()}; }
Eigen::Vector2d left_of(const Eigen::Vector2d& d) { return {-d.y(), d.x()}; }

}  // namespace

void Path::add(const Eigen::Vector2d& start, double heading, double length, double curvature) {
  if (length <= 0) return;
  Element element;
  element.begin = this->length();
  element.end = element.begin + length;
  element.start = start;
  element.heading = heading;
  element.curvature = curvature;
  elements_.push_back(element);
}

Path Path::fillet(const std::vector<Eigen::Vector2d>& corners, const std::vector<double>& radii) {
  const std::size_t n = corners.size();
  if (n < 2 || radii.size() != n) throw std::invalid_argument("fillet: bad polyline");
  std::vector<Eigen::Vector2d> directions(n - 1);
  std::vector<double> lengths(n - 1), turns(n, 0.0), tangents(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    lengths[i] = (corners[i + 1] - corners[i]).norm();
    directions[i] = (corners[i + 1] - corners[i]) / lengths[i];
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector2d& a = directions[i - 1];
    const Eigen::Vector2d& b = directions[i];
    turns[i] = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    tangents[i] = radii[i] * std::tan(std::abs(turns[i]) / 2);
  }
  for (std::size_t i = 0; i + 1 < n; ++i)
    if (tangents[i] + tangents[i + 1] > lengths[i] + 1e-9)
      throw std::invalid_argument("fillet: arcs overlap on a segment");

  Path path;
  path.corner_distances_.push_back(0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double heading = heading_of(directions[i]);
    path.add(corners[i] + directions[i] * tangents[i], heading,
             lengths[i] - tangents[i] - tangents[i + 1], 0.0);
    const std::size_t corner = i + 1;
    path.corner_distances_.push_back(path.length() + tangents[corner]);
    if (corner + 1 < n && tangents[corner] > 0) {
      const double radius = radii[corner];
      path.add(corners[corner] - directions[i] * tangents[corner], heading,
               radius * std::abs(turns[corner]), std::copysign(1.0 / radius, turns[corner]));
    }
  }
  return path;
}

const Path::Element& Path::element_at(double s) const {
  const auto it = std::lower_bound(elements_.begin(), elements_.end(), s,
                                   [](const Element& e, double value) { return e.end < value; });
  return it == elements_.end() ? elements_.back() : *it;
}

PathPoint Path::at(double s) const {
  s = std::clamp(s, 0.0, length());
  const Element& e = element_at(s);
  const double ds = s - e.begin;
  PathPoint point;
  if (e.curvature == 0) {
    point.heading = e.heading;
    point.position = e.start + ds * Eigen::Vector2d(std::cos(e.heading), std::sin(e.heading));
  } else {
    point.heading = e.heading + e.curvature * ds;
    point.position = e.start + Eigen::Vector2d(std::sin(point.heading) - std::sin(e.heading),
                                               std::cos(e.heading) - std::cos(point.heading)) /
                                   e.curvature;
  }
  return point;
}

double Path::curvature(double s) const {
  return element_at(std::clamp(s, 0.0, length())).curvature;
}

Drive::Drive(Path path, const std::vector<Stop>& stops, const DriveLimits& limits,
             std::uint64_t seed)
    : path_(std::move(path)) {
  const double length = path_.length();
  const auto samples = static_cast<std::size_t>(std::ceil(length / step_)) + 1;
  step_ = length / static_cast<double>(samples - 1);

  // Cruise speed changes every 120 m; turns cap it so that the lateral acceleration stays
  // within the limit (checked over each sample's neighbourhood, where an arc may begin).
  std::vector<double> limit(samples), dwell(samples, 0.0);
  for (std::size_t i = 0; i < samples; ++i) {
    const double s = static_cast<double>(i) * step_;
    const double cruise =
        limits.min_cruise_speed + (limits.max_speed - limits.min_cruise_speed) *
                                      unit(hash_combine(seed, static_cast<std::uint64_t>(s / 120)));
    double curvature = 0;
    for (double offset : {-0.5 * step_, 0.0, 0.5 * step_})
      curvature = std::max(curvature, std::abs(path_.curvature(s + offset)));
    limit[i] = curvature > 0 ? std::min(cruise, std::sqrt(limits.lateral_acceleration / curvature))
                             : cruise;
  }
  for (const Stop& stop : stops) {
    const auto i =
        static_cast<std::size_t>(std::lround(std::clamp(stop.distance, 0.0, length) / step_));
    limit[i] = 0;
    dwell[i] += stop.dwell;
  }

  speed_.assign(samples, 0.0);
  speed_[0] = std::min(limit[0], limits.initial_speed);
  for (std::size_t i = 0; i + 1 < samples; ++i)
    speed_[i + 1] =
        std::min(limit[i + 1], std::sqrt(speed_[i] * speed_[i] + 2 * limits.acceleration * step_));
  for (std::size_t i = samples - 1; i > 0; --i)
    speed_[i - 1] =
        std::min(speed_[i - 1], std::sqrt(speed_[i] * speed_[i] + 2 * limits.deceleration * step_));

  arrive_.assign(samples, 0.0);
  depart_.assign(samples, 0.0);
  depart_[0] = dwell[0];
  for (std::size_t i = 0; i + 1 < samples; ++i) {
    // Uniform acceleration between samples: the time is the distance over the mean speed. Two
    // adjacent stops would leave no speed; they are merged by the rounding above.
    const double mean_speed = std::max(0.5 * (speed_[i] + speed_[i + 1]), 1e-6);
    arrive_[i + 1] = depart_[i] + step_ / mean_speed;
    depart_[i + 1] = arrive_[i + 1] + dwell[i + 1];
  }
}

Drive::Motion Drive::motion_at(double t) const {
  t = std::clamp(t, 0.0, duration());
  // The last sample arriving at or before t.
  const auto after = std::upper_bound(arrive_.begin(), arrive_.end(), t);
  const auto i = static_cast<std::size_t>(std::distance(arrive_.begin(), after)) - 1;
  const double s = static_cast<double>(i) * step_;
  if (t <= depart_[i] || i + 1 == speed_.size()) return {s, t <= depart_[i] ? speed_[i] : 0.0};
  const double tau = t - depart_[i];
  const double v0 = speed_[i], v1 = speed_[i + 1];
  const double acceleration = (v1 * v1 - v0 * v0) / (2 * step_);
  return {std::min(s + v0 * tau + 0.5 * acceleration * tau * tau, s + step_),
          std::max(v0 + acceleration * tau, 0.0)};
}

double Drive::distance_at(double t) const { return motion_at(t).distance; }
double Drive::speed_at(double t) const { return motion_at(t).speed; }

Drive plan_drive(std::uint64_t seed, double min_length, const DriveLimits& limits) {
  using city::kBlockPeriod;
  using city::kLaneOffset;
  enum class Manoeuvre { straight, left, right, u_turn };
  Rng rng(hash_combine(seed, 0x726f757465ULL));

  // Lane-centre polyline through the intersections; each corner keeps its rounding radius.
  std::vector<Eigen::Vector2d> corners{{15.0, -kLaneOffset}};
  std::vector<double> radii{0.0};
  struct PlannedStop {
    std::size_t corner;
    double dwell;
  };
  std::vector<PlannedStop> planned_stops;
  Eigen::Vector2d node(kBlockPeriod, 0.0), direction(1.0, 0.0);
  double length = 0;
  std::size_t measured = 1;  // corners whose incoming segment is in `length`
  for (int k = 0; length < min_length + kBlockPeriod; ++k) {
    Manoeuvre manoeuvre = Manoeuvre::straight;
    if (k == 1) {
      manoeuvre = rng.chance(0.5) ? Manoeuvre::left : Manoeuvre::right;
    } else if (k == 2) {
      manoeuvre = Manoeuvre::u_turn;
    } else if (k > 2) {
      const double r = rng.uniform();
      manoeuvre = r < 0.45   ? Manoeuvre::straight
                  : r < 0.7  ? Manoeuvre::left
                  : r < 0.95 ? Manoeuvre::right
                             : Manoeuvre::u_turn;
    }
    const bool stops = manoeuvre != Manoeuvre::u_turn && (k == 1 || (k > 2 && rng.chance(0.3)));
    if (stops) planned_stops.push_back({corners.size(), rng.uniform(4.0, 9.0)});

    const Eigen::Vector2d lane = kLaneOffset * right_of(direction);
    Eigen::Vector2d next = direction;
    if (manoeuvre == Manoeuvre::straight) {
      corners.push_back(node + lane);
      radii.push_back(0.0);
    } else if (manoeuvre == Manoeuvre::u_turn) {
      // A keyhole through the intersection: swing right, then a wide left loop of ~5 m radius,
      // which a car can drive, back into the opposite lane.
      const Eigen::Vector2d f = direction, l = left_of(direction);
      for (const auto& [along, across, radius] : {std::tuple{-8.0, -2.0, 6.0},
                                                  {0.0, -6.5, 5.0},
                                                  {6.5, 0.0, 5.0},
                                                  {0.0, 6.5, 5.0},
                                                  {-8.0, 2.0, 6.0}}) {
        corners.push_back(node + along * f + across * l);
        radii.push_back(radius);
      }
      next = -direction;
    } else {
      next = manoeuvre == Manoeuvre::left ? left_of(direction) : right_of(direction);
      corners.push_back(node + lane + kLaneOffset * right_of(next));
      radii.push_back(manoeuvre == Manoeuvre::left ? 9.0 : 6.0);
    }
    for (; measured < corners.size(); ++measured)
      length += (corners[measured] - corners[measured - 1]).norm();
    direction = next;
    node += kBlockPeriod * direction;
  }
  corners.push_back(node - 0.5 * kBlockPeriod * direction + kLaneOffset * right_of(direction));
  radii.push_back(0.0);

  Path path = Path::fillet(corners, radii);
  // The car waits at the stop line, ~13 m before the lanes' meeting point in the intersection.
  std::vector<Stop> stops;
  for (const PlannedStop& planned : planned_stops)
    stops.push_back({path.corner_distance(planned.corner) - 13.0, planned.dwell});
  return Drive(std::move(path), stops, limits, seed);
}

}  // namespace matchloc::synth
