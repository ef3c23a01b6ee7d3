// The matchers by name as the program gets them, built with or without LibTorch: the classical
// ones never open the learned library (libmatchloc_learned.so), the learned ones are listed
// without opening it and, without LibTorch, refused with a clear InputError.
#include "matchers/factory.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "support/input_error.h"

namespace matchloc {
namespace {

const std::vector<std::string> kClassical = {"sift", "orb", "akaze", "dis"};

TEST(Matchers, TheClassicalOnesComeFirstAndDoNotOpenTheLearnedLibrary) {
  configure_threads(2);
  const std::vector<std::string> names = matcher_names();
  ASSERT_GE(names.size(), kClassical.size());
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 4), kClassical);
  cv::Mat image(96, 128, CV_8U);
  cv::RNG(3).fill(image, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.5);
  for (const std::string& name : kClassical) {
    const auto matcher = make_matcher(name);
    EXPECT_EQ(matcher->name(), name);
    matcher->match(*matcher->prepare(image, {}), *matcher->prepare(image, {}));
  }
  EXPECT_THROW(make_matcher("magic"), InputError);
  EXPECT_FALSE(learned_library_loaded());
}

#ifndef MATCHLOC_WITH_TORCH
TEST(Matchers, LearnedNamesWithoutLibTorchAreBadInput) {
  EXPECT_EQ(matcher_names(), kClassical);
  EXPECT_TRUE(flow_estimator_names().empty());
  for (const std::string name : {"xfeat", "loftr", "aliked", "raft"})
    testing::expect_input_error([&] { make_matcher(name); }, {name, "MATCHLOC_WITH_TORCH=OFF"});
  testing::expect_input_error([] { make_flow_estimator("raft"); },
                              {"--flow", "MATCHLOC_WITH_TORCH=OFF"});
  EXPECT_FALSE(learned_library_loaded());
}
#endif

}  // namespace
}  // namespace matchloc
