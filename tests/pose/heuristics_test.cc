// The paper's heuristics applied to measured and failed two-view estimates.
#include "pose/heuristics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "synthetic_views.h"

namespace matchloc {
namespace {

using testing::kitti_camera;
using testing::rotation_error;

TwoViewResult measured_clean_pair(unsigned seed) {
  std::mt19937 rng(seed);
  const auto pair = testing::make_pair(kitti_camera(), testing::SceneSpec{}, rng);
  TwoViewResult result = estimate_two_view(pair.matches, kitti_camera(), TwoViewOptions{});
  EXPECT_TRUE(result.geometry);
  return result;
}

TEST(Heuristics, ConstantMagnitudeScalesTheMeasuredDirection) {
  const TwoViewResult measured = measured_clean_pair(1);
  HeuristicOptions options;
  options.constant_m = 7.5;
  const PairPose posed = apply_heuristics(measured, 1.3, options);
  EXPECT_EQ(posed.path, PosePath::essential);
  EXPECT_EQ(posed.scale_origin, ScaleOrigin::constant);
  EXPECT_NEAR((posed.pose.t - 7.5 * measured.geometry->direction).norm(), 0.0, 1e-12);
  EXPECT_EQ(posed.pose.R, measured.geometry->R);
}

TEST(Heuristics, SpeedTimesIntervalGivesTheMagnitude) {
  HeuristicOptions options;
  options.scale_source = ScaleSource::speed;
  options.speed_mps = 6.0;
  const PairPose posed = apply_heuristics(measured_clean_pair(2), 2.5, options);
  EXPECT_NEAR(posed.pose.t.norm(), 15.0, 1e-9);
  EXPECT_EQ(posed.scale_origin, ScaleOrigin::speed);
  EXPECT_DOUBLE_EQ(translation_magnitude(0.5, options), 3.0);
  EXPECT_THROW(translation_magnitude(-1.0, options), InputError);
  EXPECT_THROW(translation_magnitude(std::nan(""), options), InputError);
  options.scale_source = ScaleSource::constant;  // the constant, whatever the interval
  EXPECT_DOUBLE_EQ(translation_magnitude(-1.0, options), 10.0);
}

TEST(Heuristics, NothingMeasuredTurnsByPiAndDrivesAhead) {
  TwoViewResult failed;
  failed.failure = MeasurementFailure::no_overlap;
  const PairPose posed = apply_heuristics(failed, 1.0, HeuristicOptions{});
  EXPECT_EQ(posed.path, PosePath::no_overlap);
  EXPECT_NEAR(rotation_error(posed.pose.R, rotation_about(Eigen::Vector3d::UnitY(), kPi)), 0,
              1e-12);
  // Camera b's centre 10 m ahead of a along a's optical axis.
  EXPECT_NEAR((posed.pose.inverse().t - Eigen::Vector3d(0, 0, 10)).norm(), 0, 1e-9);
}

TEST(Heuristics, NoOverlapAxisHeadingAndSpeedAreConfigurable) {
  HeuristicOptions options;
  options.no_overlap.axis = Eigen::Vector3d::UnitX();  // a camera mounted on its side
  options.no_overlap.heading = Eigen::Vector3d(0, -2, 0);
  options.scale_source = ScaleSource::speed;
  options.speed_mps = 4.0;
  TwoViewResult failed;
  failed.failure = MeasurementFailure::degenerate;
  const PairPose posed = apply_heuristics(failed, 0.5, options);
  EXPECT_EQ(posed.path, PosePath::degenerate);
  EXPECT_NEAR(rotation_error(posed.pose.R, rotation_about(Eigen::Vector3d::UnitX(), kPi)), 0,
              1e-12);
  EXPECT_NEAR((posed.pose.inverse().t - Eigen::Vector3d(0, -2, 0)).norm(), 0, 1e-9);
}

TEST(Heuristics, RejectsOptionsOutOfRange) {
  for (const auto& change : std::vector<void (*)(HeuristicOptions&)>{
           [](HeuristicOptions& o) { o.constant_m = -1; },
           [](HeuristicOptions& o) {
             o.scale_source = ScaleSource::speed;  // a speed source needs a speed
           },
           [](HeuristicOptions& o) {
             o.scale_source = ScaleSource::speed;
             o.speed_mps = std::nan("");
           },
           [](HeuristicOptions& o) { o.no_overlap.axis.setZero(); },
           [](HeuristicOptions& o) { o.no_overlap.heading.setZero(); }}) {
    HeuristicOptions options;
    change(options);
    EXPECT_THROW(options.validate(), InputError);
    EXPECT_THROW(apply_heuristics(TwoViewResult{}, 1.0, options), InputError);
  }
  EXPECT_NO_THROW(HeuristicOptions{}.validate());
}

TEST(Heuristics, NamesOfPathsAndScaleSources) {
  EXPECT_EQ(to_string(PosePath::essential), "essential");
  EXPECT_EQ(to_string(PosePath::stationary), "stationary");
  EXPECT_EQ(to_string(PosePath::no_overlap), "no_overlap");
  EXPECT_EQ(to_string(PosePath::degenerate), "degenerate");
  for (const std::string name : {"const", "speed", "ground", "auto"})
    EXPECT_EQ(to_string(parse_scale_source(name)), name);
  EXPECT_THROW(parse_scale_source("carried"), InputError);  // a pair's origin, not a source
  EXPECT_EQ(to_string(ScaleOrigin::carried), "carried");
}

TEST(Heuristics, GroundAndAutoFallBackToTheSpeedWhereGivenElseTheConstant) {
  HeuristicOptions options;
  options.scale_source = ScaleSource::ground;
  options.speed_mps = 5;  // ground falls back to the constant, whatever the speed
  EXPECT_EQ(fallback_origin(options), ScaleOrigin::constant);
  EXPECT_EQ(translation_magnitude(2.0, options), 10.0);
  options.scale_source = ScaleSource::automatic;
  EXPECT_EQ(fallback_origin(options), ScaleOrigin::speed);
  EXPECT_EQ(translation_magnitude(2.0, options), 10.0);  // 5 m/s * 2 s
  EXPECT_EQ(translation_magnitude(1.0, options), 5.0);
  options.speed_mps = 0;  // no speed known
  EXPECT_EQ(fallback_origin(options), ScaleOrigin::constant);
  EXPECT_EQ(translation_magnitude(1.0, options), 10.0);
  options.speed_mps = -1;
  EXPECT_THROW(options.validate(), InputError);
}

}  // namespace
}  // namespace matchloc
