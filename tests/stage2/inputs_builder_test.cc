#include <gtest/gtest.h>

#include "core/error.h"
#include "inputs_sequence.h"
#include "matchers/factory.h"
#include "stage2/inputs/pair_inputs.h"

namespace matchloc::stage2 {
namespace {

double pose_difference(const Pose& a, const Pose& b) {
  return rotation_angle(a.R.transpose() * b.R) + (a.t - b.t).norm();
}

TEST(PairInputs, OneSamplePerConsecutivePairWithTheTruthAsTarget) {
  const io::Sequence& sequence = testing::inputs_sequence();
  ASSERT_TRUE(sequence.ground_truth.has_value());
  const PairInputs inputs =
      build_pair_inputs(sequence, *make_matcher("sift"), OdometryOptions{}, PairInputOptions{});
  ASSERT_EQ(inputs.pairs.size(), sequence.frames.size() - 1);
  const auto& truth = *sequence.ground_truth;
  int measured_close = 0;
  for (std::size_t i = 0; i < inputs.pairs.size(); ++i) {
    const PairInput& p = inputs.pairs[i];
    EXPECT_EQ(p.from, i);
    EXPECT_EQ(p.to, i + 1);
    const PairSample& s = p.sample;
    EXPECT_EQ(s.image_a.size(), cv::Size(416, 128));
    EXPECT_EQ(s.depth_a.type(), CV_32F);
    EXPECT_EQ(s.flow.type(), CV_32FC2);
    EXPECT_EQ(s.camera.width, 416);
    EXPECT_NEAR(s.camera.fx, sequence.camera.fx * 416.0 / 320.0, 1e-9);
    EXPECT_NEAR(s.camera.fy, sequence.camera.fy * 128.0 / 240.0, 1e-9);
    EXPECT_NEAR(s.dt, sequence.frames[i + 1].timestamp - sequence.frames[i].timestamp, 1e-12);
    EXPECT_LT(pose_difference(s.target, truth[i + 1].inverse() * truth[i]), 1e-9);
    // The stage-1 rotation is the measured one: close to the truth where measured.
    if (rotation_angle(s.stage1.R.transpose() * s.target.R) < 0.02) ++measured_close;
    if (p.path == PosePath::essential)
      EXPECT_GT(cv::countNonZero(s.depth_a), 0) << "pair " << i;
    else
      EXPECT_EQ(cv::countNonZero(s.depth_a), 0) << "pair " << i << ": nothing triangulated";
  }
  EXPECT_GE(measured_close, 3);
}

// RAFT estimates flow at every pixel; the densified matches leave gaps (NaN).
TEST(PairInputs, RaftFlowComesFromTheLearnedLibraryOrSaysWhatIsMissing) {
  const io::Sequence& sequence = testing::inputs_sequence();
  PairInputOptions options;
  options.flow = "raft";
  options.depth = "none";
  options.size = {96, 64};
#ifdef MATCHLOC_WITH_TORCH
  const PairInputs inputs =
      build_pair_inputs(sequence, *make_matcher("sift"), OdometryOptions{}, options);
  ASSERT_EQ(inputs.pairs.size(), sequence.frames.size() - 1);
  for (const PairInput& p : inputs.pairs) {
    ASSERT_EQ(p.sample.flow.type(), CV_32FC2);
    ASSERT_EQ(p.sample.flow.size(), cv::Size(96, 64));
    EXPECT_TRUE(cv::checkRange(p.sample.flow)) << "pair " << p.from;
  }
#else
  try {
    build_pair_inputs(sequence, *make_matcher("sift"), OdometryOptions{}, options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("LibTorch"), std::string::npos) << e.what();
  }
#endif
}

TEST(PairInputs, LongerStepsAreMeasuredFromThePreparedFrames) {
  const io::Sequence& sequence = testing::inputs_sequence();
  PairInputOptions options;
  options.steps = {1, 2};
  options.flow = "dis";
  options.depth = "none";
  const PairInputs inputs =
      build_pair_inputs(sequence, *make_matcher("sift"), OdometryOptions{}, options);
  const std::size_t n = sequence.frames.size();
  ASSERT_EQ(inputs.pairs.size(), (n - 1) + (n - 2));
  int twos = 0;
  for (const PairInput& p : inputs.pairs) {
    EXPECT_EQ(p.to - p.from, static_cast<std::size_t>(p.step));
    EXPECT_EQ(cv::countNonZero(p.sample.depth_a), 0);
    const auto& truth = *sequence.ground_truth;
    EXPECT_LT(pose_difference(p.sample.target, truth[p.to].inverse() * truth[p.from]), 1e-9);
    if (p.step == 2) ++twos;
  }
  EXPECT_EQ(twos, static_cast<int>(n - 2));
}

TEST(PairInputs, ResizeScalesFlowAndIntrinsics) {
  PairSample s;
  s.image_a = cv::Mat(20, 40, CV_8U, cv::Scalar(7));
  s.image_b = s.image_a.clone();
  s.depth_a = cv::Mat(20, 40, CV_32F, cv::Scalar(2));
  s.depth_b = s.depth_a.clone();
  s.flow = cv::Mat(20, 40, CV_32FC2, cv::Scalar(4, 2));
  s.camera.fx = s.camera.fy = 30;
  s.camera.cx = 19.5;
  s.camera.cy = 9.5;
  s.camera.width = 40;
  s.camera.height = 20;
  const PairSample r = resize_sample(s, cv::Size(80, 10));
  EXPECT_NEAR(r.flow.at<cv::Vec2f>(3, 3)[0], 8.f, 1e-6);
  EXPECT_NEAR(r.flow.at<cv::Vec2f>(3, 3)[1], 1.f, 1e-6);
  EXPECT_NEAR(r.camera.fx, 60, 1e-12);
  EXPECT_NEAR(r.camera.fy, 15, 1e-12);
  EXPECT_NEAR(r.camera.cx, 39.5, 1e-12);  // still the centre
  EXPECT_NEAR(r.camera.cy, 4.5, 1e-12);
  EXPECT_FLOAT_EQ(r.depth_a.at<float>(5, 5), 2.f);
}

TEST(PairInputs, BadOptionsAreInputErrors) {
  PairInputOptions options;
  options.flow = "raft-typo";
  EXPECT_THROW(options.validate(), InputError);
  options = {};
  options.depth = "midas-typo";
  EXPECT_THROW(options.validate(), InputError);
  options = {};
  options.steps = {0};
  EXPECT_THROW(options.validate(), InputError);
}

}  // namespace
}  // namespace matchloc::stage2
