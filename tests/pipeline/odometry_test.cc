// Stage 1 end to end: the synthetic sequence and KITTI 07 at 1 Hz, rotation error under bounds;
// frame by frame as in batch.
#include "pipeline/odometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/error.h"
#include "eval/metrics.h"
#include "io/image.h"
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

// KITTI 07 at 1 Hz: every tenth frame from `phase`.
io::Sequence kitti07_at_1hz(int phase) {
  io::ReadOptions read;
  read.every = 10;
  read.phase = phase;
  return io::read_sequences(testing::shared_path("data/kitti/sequences/07").string(), read).at(0);
}

// The automatic metric scale under KITTI's camera, 1.65 m above the road; no speed.
OdometryOptions metric_scale_options() {
  OdometryOptions options;
  options.heuristics.scale_source = ScaleSource::automatic;
  options.mount = CameraMount{1.65};
  return options;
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

// Metric scale with no speed given: the road under a camera 1.65 m high, its normal levelled
// with the directions of travel, the ratios of shared points between the ground planes.
// Phases 0 and 6: R_t 0.11 and 0.50 m measured (the normal held at +y: 0.83 and 0.17; the
// paper's 10 m: about 4 m).
TEST(Odometry, Kitti07GroundPlaneScaleWithoutASpeed) {
  MATCHLOC_REQUIRE_SHARED("data/kitti/sequences/07/image_0/000000.png");
  OdometryOptions options = metric_scale_options();
  double translation_m = 0;
  for (const int phase : {0, 6}) {
    const io::Sequence sequence = kitti07_at_1hz(phase);
    const OdometryResult result = run_odometry(sequence, *make_matcher("sift"), options);
    ASSERT_EQ(result.pairs.size(), 15u);
    translation_m +=
        eval::challenge_errors(truth_at_used_frames(sequence, result), result.trajectory.poses)
            .translation_m /
        2;
    int ground = 0;
    for (const PairReport& pair : result.pairs) {
      ground += pair.pose.scale_origin == ScaleOrigin::ground;
      EXPECT_NE(pair.pose.scale_origin, ScaleOrigin::constant) << pair.from << "->" << pair.to;
    }
    EXPECT_GE(ground, 3) << "phase " << phase;
  }
  EXPECT_LT(translation_m, 0.4);

  // The ground source alone levels its normal over the same window: the directions put it
  // 0.8-1.0 degrees from +y, towards the front (the first pairs have too few directions).
  const io::Sequence sequence = kitti07_at_1hz(6);
  options.heuristics.scale_source = ScaleSource::ground;
  const OdometryResult ground = run_odometry(sequence, *make_matcher("sift"), options);
  int levelled = 0;
  for (const PairReport& pair : ground.pairs)
    levelled += pair.ground && pair.ground->normal.z() > std::sin(0.5 * kPi / 180);
  EXPECT_GE(levelled, 5);  // 8 measured; none when its window held one pair
  options.mount.reset();   // the ground source needs one, from somewhere
  EXPECT_THROW(run_odometry(sequence, *make_matcher("sift"), options), InputError);
}

// The window bundle adjustment over KITTI 07 phase 0 at 1 Hz: it runs on every window of at
// least two pairs, lowers each window's reprojection error and keeps the rotations where the
// two-view estimate has them (R_r measured 0.00211 rad with it, 0.00203 without; over the ten
// phases 0.00223 and 0.00225), and the metric lengths.
TEST(Odometry, Kitti07WindowBundleAdjustment) {
  MATCHLOC_REQUIRE_SHARED("data/kitti/sequences/07/image_0/000000.png");
  if (!bundle_adjustment_available()) GTEST_SKIP() << "built without Ceres";
  const io::Sequence sequence = kitti07_at_1hz(0);
  OdometryOptions options = metric_scale_options();
  options.bundle.mode = BundleMode::window;
  const OdometryResult result = run_odometry(sequence, *make_matcher("sift"), options);
  ASSERT_EQ(result.pairs.size(), 15u);
  std::size_t lowered = 0;
  for (std::size_t k = 1; k < result.pairs.size(); ++k) {
    const PairReport& pair = result.pairs[k];
    ASSERT_TRUE(pair.bundle) << "pair " << k;
    EXPECT_TRUE(pair.bundle->usable);
    EXPECT_GT(pair.bundle->points, 200u);
    // The robust cost falls; the plain RMS may rise a little where an outlier is let go.
    EXPECT_LT(pair.bundle->final_rms_px, 1.01 * pair.bundle->initial_rms_px);
    lowered += pair.bundle->final_rms_px < pair.bundle->initial_rms_px;
    EXPECT_NE(std::find(pair.amended_by.begin(), pair.amended_by.end(), "ba"),
              pair.amended_by.end());
  }
  EXPECT_GE(lowered, 12u);
  const eval::ChallengeErrors errors =
      eval::challenge_errors(truth_at_used_frames(sequence, result), result.trajectory.poses);
  EXPECT_LT(errors.rotation_rad, 0.0025);
  EXPECT_LT(errors.translation_m, 1.0);  // 0.83 m measured, as without it
}

// --ba full over the same phase: the window's adjustments, then every pair adjusted at once at
// the end, from the first frame, with a lower reprojection error over the sequence's points.
TEST(Odometry, Kitti07FullBundleAdjustment) {
  MATCHLOC_REQUIRE_SHARED("data/kitti/sequences/07/image_0/000000.png");
  if (!bundle_adjustment_available()) GTEST_SKIP() << "built without Ceres";
  const io::Sequence sequence = kitti07_at_1hz(0);
  OdometryOptions options = metric_scale_options();
  options.bundle.mode = BundleMode::window;
  const OdometryResult window = run_odometry(sequence, *make_matcher("sift"), options);
  EXPECT_FALSE(window.sequence_bundle);
  options.bundle.mode = BundleMode::full;
  const OdometryResult full = run_odometry(sequence, *make_matcher("sift"), options);
  ASSERT_TRUE(full.sequence_bundle);
  const BundleAdjustmentSummary& summary = *full.sequence_bundle;
  EXPECT_TRUE(summary.usable);
  EXPECT_GT(summary.points, 1500u);                                // 1957 of 15 pairs
  EXPECT_LT(summary.final_rms_px, 0.95 * summary.initial_rms_px);  // 0.308 -> 0.275 px
  ASSERT_EQ(full.pairs.size(), window.pairs.size());
  double moved = 0;
  for (std::size_t k = 0; k < full.pairs.size(); ++k) {
    const std::vector<std::string>& by = full.pairs[k].amended_by;
    EXPECT_NE(std::find(by.begin(), by.end(), "ba"), by.end()) << "pair " << k;
    moved = std::max(moved, (full.pairs[k].pose.pose.t - window.pairs[k].pose.pose.t).norm());
  }
  EXPECT_GT(moved, 1e-3);  // the end's adjustment changed the window's poses
  const eval::ChallengeErrors errors =
      eval::challenge_errors(truth_at_used_frames(sequence, full), full.trajectory.poses);
  EXPECT_LT(errors.rotation_rad, 0.0025);
  EXPECT_LT(errors.translation_m, 1.0);
}

TEST(Odometry, BundleAdjustmentWithoutCeresIsRefusedWithAReason) {
  BundleOptions options;
  options.mode = BundleMode::window;
  if (bundle_adjustment_available()) {
    EXPECT_NO_THROW(options.validate());
  } else {
    EXPECT_THROW(options.validate(), InputError);
  }
  options.window_frames = 2;
  EXPECT_THROW(options.validate(), InputError);
}

// Frame by frame gives exactly the batch run's poses (run_odometry feeds the same stream), with
// the automatic scale amending the poses still in its window; what add() returns is the newest
// pose as known then.
TEST(OdometryStream, EqualsTheBatchRunFrameByFrame) {
  const auto dir = write_synthetic("odometry-stream", 4, 10, 320, 240);
  const io::Sequence sequence = io::read_sequences(dir.string(), {}).at(0);
  OdometryOptions options;
  options.mask.detect_static_regions = false;  // a stream is given its mask
  options.heuristics.scale_source = ScaleSource::automatic;
  const std::unique_ptr<Matcher> matcher = make_matcher("sift");
  const OdometryResult batch = run_odometry(sequence, *matcher, options);

  OdometryStream stream(sequence.camera, *matcher, options);
  for (std::size_t i = 0; i < sequence.frames.size(); ++i) {
    const Pose pose =
        stream.add(io::load_gray(sequence.frames[i].image_path), sequence.frames[i].timestamp, i);
    ASSERT_EQ(stream.frames(), i + 1);
    EXPECT_TRUE(pose.matrix().isApprox(stream.poses().back().matrix(), 1e-12)) << i;
  }
  const OdometryResult streamed = stream.finish();
  ASSERT_EQ(streamed.trajectory.size(), batch.trajectory.size());
  for (std::size_t i = 0; i < batch.trajectory.size(); ++i) {
    EXPECT_EQ(streamed.trajectory.poses[i].matrix(), batch.trajectory.poses[i].matrix()) << i;
    EXPECT_EQ(streamed.trajectory.stamps[i], batch.trajectory.stamps[i]);
  }
  ASSERT_EQ(streamed.pairs.size(), batch.pairs.size());
  for (std::size_t k = 0; k < batch.pairs.size(); ++k)
    EXPECT_EQ(streamed.pairs[k].pose.scale_origin, batch.pairs[k].pose.scale_origin) << k;
}

// A mount's reference rotation C turns every relative pose of the trajectory into C (R, t) C^T,
// and changes nothing else: the pairs' reports stay in the camera's frame.
TEST(Odometry, ReportsPosesInTheMountsReferenceFrame) {
  const auto dir = write_synthetic("odometry-reference", 4, 6, 320, 240);
  const io::Sequence sequence = io::read_sequences(dir.string(), {}).at(0);
  OdometryOptions options = metric_scale_options();
  options.mask.detect_static_regions = false;
  const std::unique_ptr<Matcher> matcher = make_matcher("orb");
  const OdometryResult camera_frame = run_odometry(sequence, *matcher, options);
  const Eigen::Vector3d w = Eigen::Vector3d(0.5, -0.2, 0.3) * (kPi / 180);
  options.mount->reference_from_camera = w;
  const OdometryResult reference_frame = run_odometry(sequence, *matcher, options);
  const Pose C{rotation_from_vector(w), Eigen::Vector3d::Zero()};
  ASSERT_EQ(reference_frame.trajectory.size(), camera_frame.trajectory.size());
  const std::vector<Pose>& a = camera_frame.trajectory.poses;
  const std::vector<Pose>& b = reference_frame.trajectory.poses;
  for (std::size_t i = 0; i + 1 < a.size(); ++i) {
    const Pose expected = C * (a[i + 1].inverse() * a[i]) * C.inverse();
    const Pose got = b[i + 1].inverse() * b[i];
    EXPECT_TRUE(got.matrix().isApprox(expected.matrix(), 1e-9)) << "pair " << i;
    EXPECT_EQ(reference_frame.pairs[i].pose.pose.matrix(),
              camera_frame.pairs[i].pose.pose.matrix());
  }
}

TEST(OdometryStream, RefusesFramesItCannotUse) {
  const auto dir = write_synthetic("odometry-stream-bad", 6, 2, 160, 120);
  const io::Sequence sequence = io::read_sequences(dir.string(), {}).at(0);
  const std::unique_ptr<Matcher> matcher = make_matcher("orb");
  OdometryStream stream(sequence.camera, *matcher, OdometryOptions{});
  const cv::Mat gray = io::load_gray(sequence.frames[0].image_path);
  EXPECT_THROW(stream.add(cv::Mat(120, 160, CV_8UC3, cv::Scalar::all(9)), 0, 0), InputError);
  EXPECT_THROW(stream.add(cv::Mat(60, 80, CV_8UC1, cv::Scalar(9)), 0, 0), InputError);  // camera
  stream.add(gray, 0, 0);
  EXPECT_THROW(stream.add(gray, 1, 0), InputError);  // the same index again
  EXPECT_THROW(stream.add(gray, std::nan(""), 1), InputError);
  EXPECT_THROW(stream.finish(), InputError);  // one frame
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
