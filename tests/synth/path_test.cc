#include "synth/path.h"

#include <gtest/gtest.h>

#include <cmath>

namespace matchloc::synth {
namespace {

constexpr double kPi = 3.141592653589793;

double angle_difference(double a, double b) { return std::remainder(a - b, 2 * kPi); }

TEST(Path, FilletRoundsACornerWithAnArcOfTheGivenRadius) {
  // 10 m east, then 10 m north, the corner rounded with r = 2: 16 m of lines and a quarter circle.
  const Path path = Path::fillet({{0, 0}, {10, 0}, {10, 10}}, {0, 2, 0});
  EXPECT_NEAR(path.length(), 16 + kPi, 1e-9);
  EXPECT_NEAR(path.curvature(9), 0.5, 1e-12);
  EXPECT_NEAR(path.curvature(1), 0.0, 1e-12);
  const PathPoint end = path.at(path.length());
  EXPECT_NEAR(end.position.x(), 10, 1e-9);
  EXPECT_NEAR(end.position.y(), 10, 1e-9);
  EXPECT_NEAR(end.heading, kPi / 2, 1e-9);
  // Measured to where the straight lanes meet: the arc's start plus its tangent length.
  EXPECT_NEAR(path.corner_distance(1), 10, 1e-9);
}

TEST(Path, PositionAndHeadingAreContinuous) {
  const Path path = Path::fillet({{0, 0}, {20, 0}, {20, -15}, {5, -15}, {5, 4}}, {0, 6, 4, 5, 0});
  const double ds = 0.01;
  for (double s = 0; s + ds <= path.length(); s += ds) {
    const PathPoint a = path.at(s), b = path.at(s + ds);
    // Moving ds along the path moves the point by ds (at most slightly less on an arc).
    EXPECT_NEAR((b.position - a.position).norm(), ds, 1e-6) << "at s = " << s;
    EXPECT_LE(std::abs(angle_difference(b.heading, a.heading)), ds / 4 + 1e-9) << "at s = " << s;
  }
}

TEST(Path, FilletRejectsArcsThatDoNotFitTheirSegments) {
  EXPECT_THROW(Path::fillet({{0, 0}, {3, 0}, {3, 3}}, {0, 5, 0}), std::invalid_argument);
  EXPECT_THROW(Path::fillet({{0, 0}}, {0}), std::invalid_argument);
}

TEST(Drive, RespectsSpeedAndAccelerationLimitsAndStops) {
  const Path path = Path::fillet({{0, 0}, {200, 0}, {200, 150}}, {0, 8, 0});
  DriveLimits limits;
  const Stop stop{120.0, 5.0};
  const Drive drive(path, {stop}, limits, 7);
  double previous_s = 0, previous_v = drive.speed_at(0), still = 0;
  const double dt = 0.05;
  for (double t = dt; t <= drive.duration(); t += dt) {
    const double s = drive.distance_at(t), v = drive.speed_at(t);
    ASSERT_GE(s, previous_s - 1e-12);
    EXPECT_LE(v, limits.max_speed + 1e-9);
    EXPECT_NEAR((s - previous_s) / dt, 0.5 * (v + previous_v), 0.2);
    EXPECT_LE((v - previous_v) / dt, limits.acceleration + 1e-6);
    EXPECT_GE((v - previous_v) / dt, -limits.deceleration - 1e-6);
    // In the arc (r = 8 m) the lateral acceleration stays within the limit.
    if (std::abs(path.curvature(s)) > 0) {
      EXPECT_LE(v * v / 8, limits.lateral_acceleration + 0.05);
    }
    if (s - previous_s == 0) still += dt;
    previous_s = s;
    previous_v = v;
  }
  EXPECT_NEAR(drive.distance_at(drive.duration()), path.length(), 1e-6);
  EXPECT_NEAR(drive.distance_at(drive.duration() + 1000), path.length(), 1e-6);
  EXPECT_NEAR(still, stop.dwell, 0.15);
}

TEST(PlanDrive, CoversTheRequestedLengthWithinTheSpeedLimit) {
  DriveLimits limits;
  const Drive drive = plan_drive(3, 2000, limits);
  EXPECT_GE(drive.path().length(), 2000);
  EXPECT_GE(drive.duration(), 2000 / limits.max_speed);
  // The u-turn reverses the heading within 40 m; two 90 degree turns are 80 m apart.
  double reversal = 0;
  for (double s = 0; s + 40 <= drive.path().length(); s += 1) {
    reversal = std::max(reversal, std::abs(angle_difference(drive.path().at(s + 40).heading,
                                                            drive.path().at(s).heading)));
  }
  EXPECT_GT(reversal, 3.1);
}

}  // namespace
}  // namespace matchloc::synth
