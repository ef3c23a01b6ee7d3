// Stage 1 end to end: the synthetic sequence and KITTI 07 at 1 Hz, rotation error under bounds.
#include "pipeline/odometry.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "eval/metrics.h"
#include "io/sequence.h"
#include "matchers/factory.h"
#include "pipeline/run_output.h"
#include "support/shared_data.h"
#include "synth/synth.h"

namespace matchloc {
namespace {

std::vector<Pose> truth_at_used_frames(const io::Sequence& sequence, const OdometryResult& r) {
  std::vector<Pose> truth;
  for (std::size_t i : r.frame_index) truth.push_back((*sequence.ground_truth)[i]);
  return truth;
}

// Mean rotation error over the pairs that the geometry could solve (not gaps or no-overlap
// pairs, whose rotation is the paper's pi heuristic).
double mean_rotation_error_of_solved_pairs(const io::Sequence& sequence, const OdometryResult& r,
                                           int& solved) {
  double sum = 0;
  solved = 0;
  for (const PairReport& pair : r.pairs) {
    if (pair.gap || pair.pose.path != PosePath::essential) continue;
    const Pose& gt_a = (*sequence.ground_truth)[pair.from];
    const Pose& gt_b = (*sequence.ground_truth)[pair.to];
    const Pose gt_rel = gt_b.inverse() * gt_a;
    sum += rotation_angle(pair.pose.pose.R.transpose() * gt_rel.R);
    ++solved;
  }
  return solved ? sum / solved : 0;
}

// A small synthetic sequence, without the flow files the refiner needs and these tests do not.
std::filesystem::path write_synthetic(const std::string& name, std::uint64_t seed, int frames,
                                      int width, int height) {
  synth::SynthOptions options;
  options.seed = seed;
  options.frames = frames;
  options.width = width;
  options.height = height;
  options.write_flow = false;
  const auto dir = testing::temp_dir(name) / "sequence";
  synth::write_sequence(dir.string(), options);
  return dir;
}

TEST(Odometry, SyntheticSequenceEndToEnd) {
  const auto dir = write_synthetic("odometry-synth", 3, 16, 480, 360);
  const std::vector<io::Sequence> sequences = io::read_sequences(dir.string(), {});
  ASSERT_EQ(sequences.size(), 1u);
  const io::Sequence& sequence = sequences[0];

  const OdometryResult result = run_odometry(sequence, *make_matcher("sift"), OdometryOptions{});
  ASSERT_EQ(result.trajectory.size(), sequence.frames.size());
  // The detector finds the hood (about a sixth of the image) and nothing like the whole image.
  EXPECT_GT(result.static_fraction, 0.05);
  EXPECT_LT(result.static_fraction, 0.35);
  int solved = 0;
  const double solved_error = mean_rotation_error_of_solved_pairs(sequence, result, solved);
  EXPECT_GE(solved, 10);
  EXPECT_LT(solved_error, 0.01) << "rad";
  // The challenge metric over all pairs stays bounded even with gaps and the u-turn in it.
  const eval::ChallengeErrors errors =
      eval::challenge_errors(truth_at_used_frames(sequence, result), result.trajectory.poses);
  EXPECT_LT(errors.rotation_rad, 0.3);
}

TEST(Odometry, Kitti07OneHertzEndToEnd) {
  MATCHLOC_REQUIRE_SHARED("data/kitti/sequences/07/image_0/000000.png");
  io::ReadOptions read;
  read.every = 10;
  read.phase = 0;
  const std::vector<io::Sequence> sequences =
      io::read_sequences(testing::shared_path("data/kitti/sequences/07").string(), read);
  ASSERT_EQ(sequences.size(), 1u);
  const io::Sequence& sequence = sequences[0];
  ASSERT_EQ(sequence.frames.size(), 16u);

  OdometryOptions options;
  options.heuristics.scale_source = ScaleSource::speed;
  options.heuristics.speed_mps = 6.08;
  const OdometryResult result = run_odometry(sequence, *make_matcher("sift"), options);
  ASSERT_EQ(result.pairs.size(), 15u);
  EXPECT_LT(result.static_fraction, 0.02);
  const eval::ChallengeErrors errors =
      eval::challenge_errors(truth_at_used_frames(sequence, result), result.trajectory.poses);
  // Plain OpenCV SIFT + RANSAC: mean 0.0032 rad over all 150 pairs; phase 0 is 15 of them.
  EXPECT_LT(errors.rotation_rad, 0.006);
  EXPECT_LT(errors.translation_m, 3.0);
  for (const PairReport& pair : result.pairs) {
    EXPECT_EQ(pair.pose.path, PosePath::essential) << pair.from << "->" << pair.to;
    EXPECT_GE(pair.two_view.estimator_inliers, 50);
    ASSERT_TRUE(pair.two_view.geometry);
    EXPECT_GE(pair.two_view.geometry->inliers.size(), 50u);
  }
}

// Metric scale with no speed given: the road under a camera 1.65 m high, the ratios of shared
// points between the ground planes. Phase 6: R_t 0.17 m measured (the paper's 10 m: 4.1 m).
TEST(Odometry, Kitti07GroundPlaneScaleWithoutASpeed) {
  MATCHLOC_REQUIRE_SHARED("data/kitti/sequences/07/image_0/000000.png");
  io::ReadOptions read;
  read.every = 10;
  read.phase = 6;
  const io::Sequence sequence =
      io::read_sequences(testing::shared_path("data/kitti/sequences/07").string(), read).at(0);
  OdometryOptions options;
  options.heuristics.scale_source = ScaleSource::automatic;
  options.mount = CameraMount{1.65};
  const OdometryResult result = run_odometry(sequence, *make_matcher("sift"), options);
  ASSERT_EQ(result.pairs.size(), 15u);
  const eval::ChallengeErrors errors =
      eval::challenge_errors(truth_at_used_frames(sequence, result), result.trajectory.poses);
  EXPECT_LT(errors.translation_m, 0.4);
  int ground = 0;
  for (const PairReport& pair : result.pairs) {
    ground += pair.pose.scale_origin == ScaleOrigin::ground;
    EXPECT_NE(pair.pose.scale_origin, ScaleOrigin::constant) << pair.from << "->" << pair.to;
  }
  EXPECT_GE(ground, 3);

  options.heuristics.scale_source = ScaleSource::ground;  // needs a mount, from somewhere
  options.mount.reset();
  EXPECT_THROW(run_odometry(sequence, *make_matcher("sift"), options), InputError);
}

TEST(RunOutput, WritesTrajectoryReportPlotAndMetrics) {
  const auto dir = write_synthetic("run-output", 5, 6, 320, 240);
  RunRequest request;
  request.input = dir.string();
  request.out_dir = (dir.parent_path() / "out").string();
  request.quiet = true;
  const RunSummary summary = run_to_folder(request);
  EXPECT_EQ(summary.pairs, 5u);
  EXPECT_FALSE(summary.metrics_table.empty());
  for (const char* name :
       {"trajectory.txt", "groundtruth.txt", "report.json", "metrics.json", "trajectory.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.parent_path() / "out" / name)) << name;
  }
}

}  // namespace
}  // namespace matchloc
