// The learned matchers as the pipeline and the CLI get them: by name, with their default weights,
// and with clear errors for wrong weights or devices.
#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "matchers/factory.h"
#include "support/input_error.h"
#include "support/shared_data.h"

namespace matchloc {
namespace {

const std::vector<std::string> kLearned = {"xfeat",  "xfeat-onnx", "loftr-coarse", "loftr",
                                           "aliked", "aliked-t16", "aliked-n16",   "raft"};

// A blurred random texture and the same texture shifted right by `shift` pixels.
cv::Mat texture(cv::Size size, int shift) {
  cv::Mat noise(size.height, size.width + 32, CV_8U);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  return noise(cv::Rect(16 - shift, 0, size.width, size.height)).clone();
}

TEST(LearnedMatchers, AreListedAfterTheClassicalOnes) {
  const std::vector<std::string> names = matcher_names();
  ASSERT_EQ(names.size(), 4 + kLearned.size());
  EXPECT_EQ(std::vector<std::string>(names.begin() + 4, names.end()), kLearned);
  EXPECT_EQ(flow_estimator_names(), std::vector<std::string>{"raft"});
  EXPECT_FALSE(learned_library_loaded());  // listing them does not open the library
}

// ctest runs each test in a process of its own: here the first learned name opens the library,
// which sets OMP_WAIT_POLICY first (unless set), applies the threads configured before, and
// throws InputError as the program's own type.
TEST(LearnedMatchers, OpenTheLibraryAtTheFirstLearnedName) {
  const bool policy_was_set = std::getenv("OMP_WAIT_POLICY") != nullptr;
  configure_threads(3);
  EXPECT_FALSE(learned_library_loaded());
  MatcherOptions options;
  options.weights = (testing::temp_dir("learned-first") / "none.safetensors").string();
  testing::expect_input_error([&] { make_matcher("aliked", options); }, {options.weights});
  EXPECT_TRUE(learned_library_loaded());
  EXPECT_EQ(at::get_num_threads(), 3);
  if (!policy_was_set) {
    EXPECT_STREQ(std::getenv("OMP_WAIT_POLICY"), "PASSIVE");
  }
  configure_threads(2);  // once open, at once
  EXPECT_EQ(at::get_num_threads(), 2);
}

// With the shipped weights every learned matcher finds a pure image shift: its matches agree
// with it (median error below 1.5 px: xfeat's keypoints lie on the pixel grid and are often 1 px
// off, as its detector's 8-pixel cells do not follow a 6-pixel shift), except the random-weight
// models, which only have to run.
TEST(LearnedMatchers, LoadTheirDefaultWeightsAndMatchAShiftedImage) {
  MATCHLOC_REQUIRE_SHARED("models/aliked-t16/aliked-t16.safetensors");
  configure_threads(2);
  // Small images keep the Debug build quick; the ONNX export of xfeat takes 640x480 only.
  const cv::Mat a = texture({320, 256}, 0), b = texture({320, 256}, 6);
  const cv::Mat vga_a = texture({640, 480}, 0), vga_b = texture({640, 480}, 6);
  MatcherOptions options;
  options.flow_iterations = 2;  // raft: enough to run every part, quick in a Debug build
  for (const std::string& name : kLearned) {
    const auto matcher = make_matcher(name, options);
    EXPECT_EQ(matcher->name().rfind(name.substr(0, 5), 0), 0u) << name;
    EXPECT_THROW(matcher->prepare(cv::Mat(), {}), std::invalid_argument) << name;
    const bool vga = name == "xfeat-onnx";
    const auto matches = matcher->match(*matcher->prepare(vga ? vga_a : a, {}),
                                        *matcher->prepare(vga ? vga_b : b, {}));
    if (name == "raft" || name == "loftr") continue;  // random weights here
    ASSERT_GE(matches.size(), 20u) << name;
    std::vector<float> errors;
    for (const Match& m : matches) errors.push_back(cv::norm(m.b - m.a - cv::Point2f(6, 0)));
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    EXPECT_LT(errors[errors.size() / 2], 1.5f) << name << ": " << matches.size() << " matches";
  }
}

TEST(LearnedMatchers, RejectWrongWeightsAndDevices) {
  MATCHLOC_REQUIRE_SHARED("models/xfeat/xfeat.safetensors");
  MatcherOptions options;
  options.weights = testing::shared_path("models/xfeat/xfeat.safetensors").string();
  for (const std::string name : {"loftr-coarse", "loftr", "aliked", "raft"})
    testing::expect_input_error([&] { make_matcher(name, options); }, {options.weights});
  options.weights = (testing::temp_dir("learned-missing") / "none.safetensors").string();
  EXPECT_THROW(make_matcher("aliked", options), InputError);
  MatcherOptions tpu;
  tpu.device = "tpu";
  EXPECT_THROW(make_matcher("aliked", tpu), InputError);
}

TEST(FlowEstimators, RaftGivesAFlowOfTheImageSize) {
  MATCHLOC_REQUIRE_SHARED("models/raft-small/raft_small_random_q8.safetensors");
  ASSERT_EQ(flow_estimator_names(), std::vector<std::string>{"raft"});
  MatcherOptions options;
  options.flow_iterations = 2;
  const auto raft = make_flow_estimator("raft", options);
  const cv::Mat flow = raft->estimate(texture({200, 136}, 0), texture({200, 136}, 3));
  EXPECT_EQ(flow.type(), CV_32FC2);
  EXPECT_EQ(flow.size(), cv::Size(200, 136));
  EXPECT_TRUE(cv::checkRange(flow));
  EXPECT_THROW(make_flow_estimator("farneback"), InputError);
}

}  // namespace
}  // namespace matchloc
