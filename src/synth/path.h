// The car's route through the synthetic city and its timing: a path of lines and circular arcs
// along the lanes (turns, a u-turn), a speed profile with stops, and s(t).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace matchloc::synth {

struct PathPoint {
  Eigen::Vector2d position;  // scene frame, metres
  double heading = 0;        // direction of travel, radians from +x towards +y
};

// An arc-length parametrised path of straight lines and circular arcs.
class Path {
 public:
  // Rounds the corners of a polyline with circular arcs of the given radii (one per interior
  // corner; a corner without a turn needs none). Throws std::invalid_argument when two arcs
  // overlap on a segment.
  static Path fillet(const std::vector<Eigen::Vector2d>& corners, const std::vector<double>& radii);

  double length() const { return elements_.empty() ? 0.0 : elements_.back().end; }
  PathPoint at(double s) const;      // s is clamped to [0, length]
  double curvature(double s) const;  // signed, 1/m, positive turning left
  // Arc length at which the car passes corner `index` of the polyline, measured as if the
  // corner were not rounded (where the two straight lanes meet).
  double corner_distance(std::size_t index) const { return corner_distances_.at(index); }

 private:
  struct Element {
    double begin = 0, end = 0;  // arc-length range
    Eigen::Vector2d start;
    double heading = 0;    // at the start
    double curvature = 0;  // 0 for a line
  };
  void add(const Eigen::Vector2d& start, double heading, double length, double curvature);
  const Element& element_at(double s) const;

  std::vector<Element> elements_;
  std::vector<double> corner_distances_;
};

struct Stop {
  double distance = 0;  // arc length where the car stands still
  double dwell = 0;     // seconds
};

struct DriveLimits {
  double max_speed = 15.0;            // m/s
  double min_cruise_speed = 9.0;      // straight stretches cruise between this and max_speed
  double lateral_acceleration = 4.5;  // m/s^2 in turns
  double acceleration = 2.0;
  double deceleration = 3.0;
  double initial_speed = 8.0;
};

// The time parametrisation of a path: the fastest speed profile within the limits that stands
// still at every stop for its dwell time.
class Drive {
 public:
  Drive(Path path, const std::vector<Stop>& stops, const DriveLimits& limits, std::uint64_t seed);

  const Path& path() const { return path_; }
  double duration() const { return depart_.back(); }
  double distance_at(double t) const;  // arc length at time t (clamped to [0, duration])
  double speed_at(double t) const;

 private:
  // Sample i is at arc length i * step_; the car arrives there at arrive_[i] and leaves at
  // depart_[i] (later only at stops), with speed_[i]; between samples it accelerates uniformly.
  struct Motion {
    double distance, speed;
  };
  Motion motion_at(double t) const;

  Path path_;
  double step_ = 0.25;
  std::vector<double> speed_, arrive_, depart_;
};

// A drive through the city at least `min_length` metres long, deterministic by seed: it goes
// straight, stops and turns at the second intersection, makes a u-turn at the third, then turns,
// stops and goes straight at random.
Drive plan_drive(std::uint64_t seed, double min_length, const DriveLimits& limits);

}  // namespace matchloc::synth
