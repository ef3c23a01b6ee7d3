#include "pipeline/static_mask.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "support/shared_data.h"
#include "synth/synth.h"

namespace matchloc {
namespace {

double masked_fraction(const cv::Mat& allowed) {
  return 1.0 - cv::countNonZero(allowed) / static_cast<double>(allowed.total());
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  return cv::countNonZero(a & b) / static_cast<double>(cv::countNonZero(a | b));
}

// Every `step`-th frame of a small synthetic sequence (default exposure changes and noise).
std::vector<cv::Mat> synthetic_frames(synth::SynthOptions options, int step, cv::Mat* body) {
  const synth::SynthSequence sequence = synth::generate_sequence(options);
  const synth::Renderer renderer(options);
  if (body != nullptr) *body = renderer.body_mask().clone();
  std::vector<cv::Mat> frames;
  for (std::size_t i = 0; i < sequence.frames.size(); i += static_cast<std::size_t>(step)) {
    cv::Mat gray;
    cv::cvtColor(renderer.render(sequence, i).image, gray, cv::COLOR_BGR2GRAY);
    frames.push_back(gray);
  }
  return frames;
}

synth::SynthOptions small_sequence(std::uint64_t seed) {
  synth::SynthOptions options;
  options.seed = seed;
  options.width = 160;
  options.height = 120;
  options.frames = 40;
  return options;
}

// Frames of fresh random texture (a scene that changes completely), with a fixed textured
// region pasted where `overlay` is set, and per-frame gain and gamma over the whole image.
std::vector<cv::Mat> textured_frames(const cv::Mat& overlay, int count) {
  cv::RNG random(3);
  cv::Mat fixed(overlay.size(), CV_32F);
  random.fill(fixed, cv::RNG::UNIFORM, 0, 1);
  cv::GaussianBlur(fixed, fixed, cv::Size(0, 0), 1.5);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < count; ++k) {
    cv::Mat scene(overlay.size(), CV_32F);
    random.fill(scene, cv::RNG::UNIFORM, 0, 1);
    cv::GaussianBlur(scene, scene, cv::Size(0, 0), 1.5);
    fixed.copyTo(scene, overlay);
    cv::normalize(scene, scene, 0.1, 0.9, cv::NORM_MINMAX);
    const double gain = 0.6 + 0.8 * random.uniform(0.0, 1.0);
    const double gamma = 0.75 + 0.6 * random.uniform(0.0, 1.0);
    cv::pow(scene * gain, gamma, scene);
    cv::Mat gray;
    scene.convertTo(gray, CV_8U, 255);
    frames.push_back(gray);
  }
  return frames;
}

TEST(StaticMask, FindsTheVehicleBodyOfSyntheticSequences) {
  for (std::uint64_t seed : {1, 2}) {
    cv::Mat body;
    const std::vector<cv::Mat> frames = synthetic_frames(small_sequence(seed), 4, &body);
    const cv::Mat found = detect_static_mask(frames) == 0;
    EXPECT_GE(iou(found, body), 0.8) << "seed " << seed;
  }
}

TEST(StaticMask, FindsNothingInSyntheticSequencesWithoutABody) {
  synth::SynthOptions options = small_sequence(1);
  options.vehicle_body = false;
  EXPECT_LT(masked_fraction(detect_static_mask(synthetic_frames(options, 4, nullptr))), 0.002);
}

TEST(StaticMask, FindsNothingOnKitti) {
  MATCHLOC_REQUIRE_SHARED("data/kitti/sequences/07/image_0");
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 160; i += 10) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    frames.push_back(cv::imread(
        testing::shared_path("data/kitti/sequences/07/image_0/" + std::string(name)).string(),
        cv::IMREAD_GRAYSCALE));
    ASSERT_FALSE(frames.back().empty()) << name;
  }
  EXPECT_LT(masked_fraction(detect_static_mask(frames)), 0.002);
}

TEST(StaticMask, IgnoresExposureAndGammaChanges) {
  cv::Mat overlay(120, 160, CV_8U, cv::Scalar(0));
  overlay.rowRange(90, 120).setTo(255);        // a body along the bottom
  overlay(cv::Rect(0, 0, 30, 20)).setTo(255);  // a watermark in a corner
  cv::Mat floating(120, 160, CV_8U, cv::Scalar(0));
  floating(cv::Rect(70, 40, 20, 20)).setTo(255);  // static, but away from the border
  const std::vector<cv::Mat> frames = textured_frames(overlay | floating, 12);
  const cv::Mat found = detect_static_mask(frames) == 0;
  EXPECT_GE(iou(found, overlay), 0.9);
  EXPECT_EQ(cv::countNonZero(found & floating), 0);

  StaticMaskOptions anywhere;
  anywhere.require_border_contact = false;
  EXPECT_GE(iou(detect_static_mask(frames, anywhere) == 0, overlay | floating), 0.85);
}

TEST(StaticMask, MasksNothingWhenTheCameraStandsStill) {
  // Everything static: no way to tell a body from the scene.
  const std::vector<cv::Mat> frames = textured_frames(cv::Mat(120, 160, CV_8U, cv::Scalar(255)), 6);
  EXPECT_EQ(masked_fraction(detect_static_mask(frames)), 0.0);
}

TEST(StaticMask, HandlesFewOrBadFrames) {
  const cv::Mat gray(40, 50, CV_8U, cv::Scalar(7));
  EXPECT_TRUE(detect_static_mask({}).empty());
  const cv::Mat two = detect_static_mask({gray, gray});
  EXPECT_EQ(two.size(), gray.size());
  EXPECT_EQ(masked_fraction(two), 0.0);
  EXPECT_THROW(detect_static_mask({gray, gray, cv::Mat(41, 50, CV_8U)}), InputError);
  EXPECT_THROW(detect_static_mask({gray, gray, cv::Mat(40, 50, CV_8UC3)}), InputError);
}

}  // namespace
}  // namespace matchloc
