// The lengths of a sequence's pairs solved from the evidence the scale stage left on them
// (solve_sequence_scales), on chains built by hand: what each piece of evidence may and may not
// move.
#include "pipeline/scale_stage.h"

#include <gtest/gtest.h>

namespace matchloc {
namespace {

// A measured pair k -> k + 1, one second long, 10 m along -z as the constant left it.
PairReport measured_pair(std::size_t k) {
  PairReport pair;
  pair.from = k;
  pair.to = k + 1;
  pair.dt = 1.0;
  pair.pose.path = PosePath::essential;
  pair.pose.scale_origin = ScaleOrigin::constant;
  pair.pose.pose.t = Eigen::Vector3d(0, 0, -10);
  return pair;
}

// A confident road plane, or a weak one (a few points).
void see_ground(PairReport& pair, double length_m, bool confident = true) {
  GroundPlaneFit fit;
  fit.scale = length_m;
  fit.confident = confident;
  fit.weak = !confident;
  fit.standard_error = confident ? 0.02 : 0.05;
  pair.ground = fit;
}

// `count` measured pairs, the first three on the road at 4 m a second, pair 3 a gap of gap_s.
std::vector<PairReport> road_then_gap(std::size_t count, double gap_s) {
  std::vector<PairReport> pairs;
  for (std::size_t k = 0; k < count; ++k) pairs.push_back(measured_pair(k));
  for (std::size_t k = 0; k < 3; ++k) see_ground(pairs[k], 4.0);
  pairs[3].dt = gap_s;
  pairs[3].gap = true;
  return pairs;
}

// `count` measured pairs, the first four on the road at `length_m` a pair, pair 4 a stop.
std::vector<PairReport> road_then_stop(std::size_t count, double length_m) {
  std::vector<PairReport> pairs;
  for (std::size_t k = 0; k < count; ++k) pairs.push_back(measured_pair(k));
  for (std::size_t k = 0; k < 4; ++k) see_ground(pairs[k], length_m);
  pairs[4].pose.path = PosePath::stationary;
  pairs[4].pose.pose.t.setZero();
  return pairs;
}

void carry(PairReport& pair, double ratio, int points, bool confident) {
  CarriedScale carried;
  carried.ratio = ratio;
  carried.points = points;
  carried.standard_error = 0.01;
  carried.confident = confident;
  pair.carried = carried;
}

// Pairs 0-2 see no ground and are tied to the rest only by the ratio of pair 3, measured on two
// points: 0.007, a speed falling 140-fold in a second. Pairs 3-5 see the road at 4 m a pair.
TEST(SequenceScales, DropARatioThatNoVehicleCouldDrive) {
  std::vector<PairReport> pairs;
  for (std::size_t k = 0; k < 6; ++k) pairs.push_back(measured_pair(k));
  for (std::size_t k = 1; k < 3; ++k) carry(pairs[k], 1.0, 30, true);
  carry(pairs[3], 0.007, 2, false);
  for (std::size_t k = 3; k < 6; ++k) see_ground(pairs[k], 4.0);
  solve_sequence_scales(pairs, ScaleOptions{});
  // The intervals' ratio stands in for it: the lengths before follow the ones after.
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(pairs[k].pose.pose.t.norm(), 4.0, 1.5) << "pair " << k;
    EXPECT_EQ(pairs[k].pose.scale_origin, ScaleOrigin::carried);
  }
  // A plausible weak ratio still counts: 1.5 (weak, sigma 0.15) puts pairs 0-2 below the rest.
  carry(pairs[3], 1.5, 3, false);
  solve_sequence_scales(pairs, ScaleOptions{});
  EXPECT_LT(pairs[2].pose.pose.t.norm(), 3.5);
  EXPECT_GT(pairs[2].pose.pose.t.norm(), 2.0);
}

// A stop (stationary pairs) splits the chain: the measured pairs after it that see no ground
// take the median metric speed of the rest, 4 m/s, times their intervals, shaped by their
// ratios; a gap
// keeps the fallback; the stop stays still.
TEST(SequenceScales, RunsNoGroundReachesTakeTheSequencesMedianSpeed) {
  std::vector<PairReport> pairs = road_then_stop(9, 4.0);
  pairs[6].dt = 2.0;  // twice as long, and measured so
  carry(pairs[6], 2.0, 40, true);
  pairs[8].dt = 30.0;
  pairs[8].gap = true;
  solve_sequence_scales(pairs, ScaleOptions{});
  EXPECT_NEAR(pairs[5].pose.pose.t.norm(), 4.0, 0.5);
  EXPECT_EQ(pairs[5].pose.scale_origin, ScaleOrigin::sequence_speed);
  EXPECT_NEAR(pairs[6].pose.pose.t.norm() / pairs[5].pose.pose.t.norm(), 2.0, 0.05);
  EXPECT_EQ(pairs[8].pose.scale_origin, ScaleOrigin::constant);
  EXPECT_DOUBLE_EQ(pairs[8].pose.pose.t.norm(), 10.0);
  EXPECT_EQ(pairs[4].pose.pose.t.norm(), 0.0);
  EXPECT_EQ(pairs[0].pose.scale_origin, ScaleOrigin::ground);
}

// No constant speed is assumed into or out of a gap: a vehicle unseen for 50 s may have stopped.
// Pairs 0-2 see the road at 4 m a second; pair 3 spans a 50 s gap and measured nothing; pairs
// 4-6 see no ground. The gap keeps its fallback instead of 4 m/s x 50 s = 200 m, and the pairs
// after it take the sequence's median speed.
TEST(SequenceScales, NoSpeedIsAssumedAcrossAGap) {
  std::vector<PairReport> pairs = road_then_gap(7, 50.0);
  pairs[3].pose.path = PosePath::degenerate;
  solve_sequence_scales(pairs, ScaleOptions{});
  EXPECT_EQ(pairs[3].pose.scale_origin, ScaleOrigin::constant);
  EXPECT_DOUBLE_EQ(pairs[3].pose.pose.t.norm(), 10.0);
  for (std::size_t k = 4; k < 7; ++k) {
    EXPECT_NEAR(pairs[k].pose.pose.t.norm(), 4.0, 0.5) << "pair " << k;
    EXPECT_EQ(pairs[k].pose.scale_origin, ScaleOrigin::sequence_speed) << "pair " << k;
  }
}

// A measured gap of 12 s that no ground plane reaches takes the median speed of the rest, 4 m/s,
// times its interval; one of 30 s keeps the fallback.
TEST(SequenceScales, AShortMeasuredGapTakesTheMedianSpeed) {
  std::vector<PairReport> pairs = road_then_gap(6, 12.0);
  pairs[5].dt = 30.0;
  pairs[5].gap = true;
  solve_sequence_scales(pairs, ScaleOptions{});
  EXPECT_NEAR(pairs[3].pose.pose.t.norm(), 48.0, 1e-6);
  EXPECT_EQ(pairs[3].pose.scale_origin, ScaleOrigin::sequence_speed);
  EXPECT_EQ(pairs[5].pose.scale_origin, ScaleOrigin::constant);
  EXPECT_DOUBLE_EQ(pairs[5].pose.pose.t.norm(), 10.0);
  ScaleOptions none;
  none.max_assumed_gap_s = 0;
  pairs[3].pose.pose.t = Eigen::Vector3d(0, 0, -10);
  pairs[3].pose.scale_origin = ScaleOrigin::constant;
  solve_sequence_scales(pairs, none);
  EXPECT_EQ(pairs[3].pose.scale_origin, ScaleOrigin::constant);
}

// Weak road planes (a few points each) give a sequence that no confident plane reaches its
// lengths, 5 m a pair and not the constant's 10; beside a confident plane they barely count.
TEST(SequenceScales, WeakGroundPlanesStandInWhereNoConfidentOneReaches) {
  std::vector<PairReport> pairs;
  for (std::size_t k = 0; k < 4; ++k) pairs.push_back(measured_pair(k));
  const double weak[] = {5.5, 4.5, 5.6, 4.4};
  for (std::size_t k = 0; k < 4; ++k) see_ground(pairs[k], weak[k], /*confident=*/false);
  for (std::size_t k = 1; k < 4; ++k) carry(pairs[k], 1.0, 30, true);
  solve_sequence_scales(pairs, ScaleOptions{});
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(pairs[k].pose.pose.t.norm(), 5.0, 0.2) << "pair " << k;
    EXPECT_EQ(pairs[k].pose.scale_origin, ScaleOrigin::weak_ground) << "pair " << k;
  }
  see_ground(pairs[3], 4.0);
  solve_sequence_scales(pairs, ScaleOptions{});
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_NEAR(pairs[k].pose.pose.t.norm(), 4.0, 0.4) << "pair " << k;
  EXPECT_EQ(pairs[3].pose.scale_origin, ScaleOrigin::ground);
}

// After a stop, a run of 20 pairs that the car drove at half the sequence's median speed, tied by
// their ratios, four of them on weak planes that say so (4 m). The median speed (8 m a pair) is
// one assumption about the whole run and counts once, not 20 times: the run follows its planes
// (about 4.8 m: sigma 0.3 once against four of 0.35), where its copies would outvote them (7.3).
TEST(SequenceScales, TheMedianSpeedCountsOnceForARunNotOncePerPair) {
  std::vector<PairReport> pairs = road_then_stop(25, 8.0);
  for (std::size_t k = 6; k < 25; ++k) carry(pairs[k], 1.0, 30, true);
  for (std::size_t k : {7, 12, 17, 22}) see_ground(pairs[k], 4.0, /*confident=*/false);
  solve_sequence_scales(pairs, ScaleOptions{});
  for (std::size_t k = 5; k < 25; ++k) {
    EXPECT_GT(pairs[k].pose.pose.t.norm(), 4.0) << "pair " << k;
    EXPECT_LT(pairs[k].pose.pose.t.norm(), 5.5) << "pair " << k;
  }
}

// Pairs 0-2 see the road at 4 m a pair; pairs 3-8 no confident plane, tied to each other by
// confident ratios of 1 and to pair 2 only by a constant speed assumed. Three weak planes in
// them at 2 m pull the run towards 2 m (about 2.5: sigma 0.35 each against the link's 0.3),
// where it took 4 m from the link alone; the road's pairs stay at 4.
TEST(SequenceScales, WeakPlanesCountWhereOnlyAssumedLinksReachAConfidentOne) {
  std::vector<PairReport> pairs;
  for (std::size_t k = 0; k < 9; ++k) pairs.push_back(measured_pair(k));
  for (std::size_t k = 0; k < 3; ++k) see_ground(pairs[k], 4.0);
  for (std::size_t k = 4; k < 9; ++k) carry(pairs[k], 1.0, 30, true);
  for (std::size_t k : {4, 5, 6}) see_ground(pairs[k], 2.0, /*confident=*/false);
  solve_sequence_scales(pairs, ScaleOptions{});
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(pairs[k].pose.pose.t.norm(), 4.0, 0.2);
  for (std::size_t k = 3; k < 9; ++k) {
    EXPECT_GT(pairs[k].pose.pose.t.norm(), 2.0) << "pair " << k;
    EXPECT_LT(pairs[k].pose.pose.t.norm(), 3.0) << "pair " << k;
  }
}

// A pair turning at `rate` radians a second about the vertical.
void turn(PairReport& pair, double rate) {
  pair.pose.pose.R = rotation_about(Eigen::Vector3d::UnitY(), rate * pair.dt);
}

// After a stop, a pair that turns 1 radian in its second takes no more than the 4.5 m/s a car
// drives a turn at 4.5 m/s^2 (v = a / omega), not the 10 m/s the straight road before gave.
TEST(SequenceScales, AnAssumedSpeedIsNoFasterThanTheTurnAllows) {
  std::vector<PairReport> pairs = road_then_stop(6, 10.0);
  turn(pairs[5], 1.0);
  solve_sequence_scales(pairs, ScaleOptions{});
  EXPECT_EQ(pairs[5].pose.scale_origin, ScaleOrigin::sequence_speed);
  EXPECT_NEAR(pairs[5].pose.pose.t.norm(), 4.5, 1e-6);
  ScaleOptions gentle;
  gentle.max_lateral_acceleration = 20;  // 20 m/s in this turn: the median speed stands
  pairs[5].pose.pose.t = Eigen::Vector3d(0, 0, -10);
  solve_sequence_scales(pairs, gentle);
  EXPECT_NEAR(pairs[5].pose.pose.t.norm(), 10.0, 1e-6);
}

// A pose the heuristics assumed between frames a second apart takes the median speed (4 m/s)
// like a measured one, not the 10 m constant; one across an 8 s gap keeps the constant.
TEST(SequenceScales, AnAssumedPoseTakesTheMedianSpeedWhereNoGapIsAcrossIt) {
  std::vector<PairReport> pairs = road_then_stop(7, 4.0);
  pairs[5].pose.path = PosePath::degenerate;
  pairs[6].pose.path = PosePath::no_overlap;
  pairs[6].dt = 8.0;
  pairs[6].gap = true;
  solve_sequence_scales(pairs, ScaleOptions{});
  EXPECT_EQ(pairs[5].pose.scale_origin, ScaleOrigin::sequence_speed);
  EXPECT_NEAR(pairs[5].pose.pose.t.norm(), 4.0, 1e-6);
  EXPECT_EQ(pairs[6].pose.scale_origin, ScaleOrigin::constant);
  EXPECT_DOUBLE_EQ(pairs[6].pose.pose.t.norm(), 10.0);
}

// A window of two pairs 0 -> 1 -> 2 that see no road, as `edit` leaves them, after which the
// automatic scale stage has processed the newer one.
template <typename Edit>
FrameWindow processed_window(Edit edit) {
  FrameWindow window(3);
  window.start({0, 0.0, {}, nullptr});
  for (std::size_t k = 0; k < 2; ++k) {
    WindowPair pair;
    pair.report = measured_pair(k);
    pair.report.pose.path = PosePath::no_overlap;  // nothing to fit a road to
    edit(k, pair.report);
    window.push({k + 1, static_cast<double>(k + 1), {}, nullptr}, std::move(pair));
  }
  const ScaleStage stage(ScaleSource::automatic, CameraMount{1.5, Eigen::Vector3d::UnitY()},
                         ScaleOptions{});
  stage.process(window, Camera{});
  return window;
}

// A stage after the scale (the refiner) may leave a pair a length of zero: the scale stage of the
// frames after it, which holds the window's oldest length as a prior, goes on (it threw an
// internal error once, on a synthetic sequence refined by a model).
TEST(ScaleStage, AZeroLengthLeftByALaterStageIsNoPrior) {
  const auto leave_zero = [](std::size_t k, PairReport& pair) {
    pair.pose.scale_origin = ScaleOrigin::ground;
    if (k == 0) pair.pose.pose.t.setZero();  // as the refiner left it
  };
  FrameWindow window(3);
  EXPECT_NO_THROW(window = processed_window(leave_zero));
  EXPECT_EQ(window.pairs().front().report.pose.pose.t.norm(), 0.0);
}

// In the window, a pair that nothing reaches takes the previous pair's metric speed (4 m/s) times
// its interval, unless it is a gap longer than max_assumed_gap_s: then it keeps the fallback.
TEST(ScaleStage, TheRecentSpeedIsNotCarriedOverALongGap) {
  for (const double gap_s : {12.0, 30.0}) {
    const FrameWindow window = processed_window([gap_s](std::size_t k, PairReport& pair) {
      if (k == 0) {
        pair.pose.scale_origin = ScaleOrigin::ground;
        pair.pose.pose.t = Eigen::Vector3d(0, 0, -4);
      } else {
        pair.dt = gap_s;
        pair.gap = true;
      }
    });
    const PairReport& gap = window.pairs().back().report;
    if (gap_s <= ScaleOptions{}.max_assumed_gap_s) {
      EXPECT_EQ(gap.pose.scale_origin, ScaleOrigin::recent_speed);
      EXPECT_NEAR(gap.pose.pose.t.norm(), 4.0 * gap_s, 1e-9);
    } else {
      EXPECT_EQ(gap.pose.scale_origin, ScaleOrigin::constant) << gap_s << " s";
      EXPECT_DOUBLE_EQ(gap.pose.pose.t.norm(), 10.0) << gap_s << " s";
    }
  }
}

// A length that only an assumed speed gave stays assumed: the window's oldest pair took the
// recent speed (4 m/s), and the pair after it is tied to it by nothing but a constant speed, so
// both are recent_speed, not carried (which the windows after would hold as measured).
TEST(ScaleStage, ALengthOnlyAnAssumedSpeedGaveStaysAssumed) {
  const FrameWindow window = processed_window([](std::size_t k, PairReport& pair) {
    if (k == 0) {
      pair.pose.scale_origin = ScaleOrigin::recent_speed;
      pair.pose.pose.t = Eigen::Vector3d(0, 0, -4);
    }
  });
  for (const WindowPair& pair : window.pairs()) {
    EXPECT_EQ(pair.report.pose.scale_origin, ScaleOrigin::recent_speed);
    EXPECT_NEAR(pair.report.pose.pose.t.norm(), 4.0, 1e-6);
  }
}

}  // namespace
}  // namespace matchloc
