// The augmentations' bookkeeping on a random sample: photometric effects change the images only,
// a seed reproduces a sample exactly, the mirror is an involution, the inputs' buffers are never
// written, and bad options and samples are named.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>

#include "stage2/augment/augment.h"
#include "support/input_error.h"

namespace matchloc::stage2 {
namespace {

// A sample of noise with unknown depth and flow here and there, a principal point off centre and
// tangential distortion, so that the mirror's cx and p2 are exercised.
PairSample random_sample(int type) {
  const cv::Size size(96, 64);
  cv::RNG rng(3);
  PairSample s;
  s.image_a.create(size, type);
  s.image_b.create(size, type);
  rng.fill(s.image_a, cv::RNG::UNIFORM, 0, 256);
  rng.fill(s.image_b, cv::RNG::UNIFORM, 0, 256);
  s.depth_a.create(size, CV_32F);
  s.depth_b.create(size, CV_32F);
  rng.fill(s.depth_a, cv::RNG::UNIFORM, 1.0, 80.0);
  rng.fill(s.depth_b, cv::RNG::UNIFORM, 1.0, 80.0);
  s.depth_a.rowRange(0, 10).setTo(0);
  s.flow.create(size, CV_32FC2);
  rng.fill(s.flow, cv::RNG::UNIFORM, -20.0, 20.0);
  s.flow.colRange(0, 7).setTo(cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()));
  s.camera.fx = s.camera.fy = 70.3;
  s.camera.cx = 49.25;
  s.camera.cy = 30.5;
  s.camera.dist = {0, 0, 1e-3, -2e-3, 0};
  s.camera.width = size.width;
  s.camera.height = size.height;
  s.dt = 1.3;
  s.target.R = rotation_about(Eigen::Vector3d(0.1, 1, 0.2).normalized(), 0.1);
  s.target.t = Eigen::Vector3d(0.3, -0.05, 0.95);
  s.stage1.R = rotation_about(Eigen::Vector3d(0.1, 1, 0.25).normalized(), 0.11);
  s.stage1.t = Eigen::Vector3d(0.35, -0.04, 0.94);
  return s;
}

// Same type, size and bytes (NaNs compare equal by their bits).
bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size()) return false;
  const std::size_t row_bytes = a.cols * a.elemSize();
  for (int r = 0; r < a.rows; ++r)
    if (std::memcmp(a.ptr(r), b.ptr(r), row_bytes) != 0) return false;
  return true;
}

bool same_pose(const Pose& a, const Pose& b) { return a.R == b.R && a.t == b.t; }

// Every field equal; `images` false skips the images (for effects that change only them).
void expect_same(const PairSample& a, const PairSample& b, bool images = true) {
  if (images) {
    EXPECT_TRUE(same_bytes(a.image_a, b.image_a));
    EXPECT_TRUE(same_bytes(a.image_b, b.image_b));
  }
  EXPECT_TRUE(same_bytes(a.depth_a, b.depth_a));
  EXPECT_TRUE(same_bytes(a.depth_b, b.depth_b));
  EXPECT_TRUE(same_bytes(a.flow, b.flow));
  EXPECT_EQ(a.camera.fx, b.camera.fx);
  EXPECT_EQ(a.camera.fy, b.camera.fy);
  EXPECT_EQ(a.camera.cx, b.camera.cx);
  EXPECT_EQ(a.camera.cy, b.camera.cy);
  EXPECT_EQ(a.camera.dist, b.camera.dist);
  EXPECT_EQ(a.camera.width, b.camera.width);
  EXPECT_EQ(a.camera.height, b.camera.height);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_TRUE(same_pose(a.target, b.target));
  EXPECT_TRUE(same_pose(a.stage1, b.stage1));
}

PairSample deep_copy(const PairSample& s) {
  PairSample copy = s;
  for (cv::Mat* m : {&copy.image_a, &copy.image_b, &copy.depth_a, &copy.depth_b, &copy.flow})
    *m = m->clone();
  return copy;
}

PhotometricOptions only(RandomEffect PhotometricOptions::*effect) {
  PhotometricOptions options;
  for (RandomEffect* e : {&options.brightness, &options.contrast, &options.gamma, &options.noise,
                          &options.blur, &options.shadow})
    e->probability = 0;
  (options.*effect).probability = 1;
  return options;
}

TEST(Photometric, EachEffectChangesBothImagesAndNothingElse) {
  for (int type : {CV_8UC1, CV_8UC3}) {
    const PairSample original = random_sample(type);
    const PairSample kept = deep_copy(original);
    for (auto effect : {&PhotometricOptions::brightness, &PhotometricOptions::contrast,
                        &PhotometricOptions::gamma, &PhotometricOptions::noise,
                        &PhotometricOptions::blur, &PhotometricOptions::shadow}) {
      PhotometricOptions options = only(effect);
      // Strengths away from the identity, so that every draw changes the image.
      RandomEffect& e = options.*effect;
      if (effect == &PhotometricOptions::brightness) e.min = 0.1;
      if (effect == &PhotometricOptions::contrast) e.max = 0.9;
      if (effect == &PhotometricOptions::gamma) e.max = 0.9;
      if (effect == &PhotometricOptions::noise) e.min = 3;
      if (effect == &PhotometricOptions::blur) e.min = 1;
      PairSample s = original;
      std::mt19937 rng(11);
      photometric(s, options, rng);
      EXPECT_EQ(s.image_a.type(), type);
      EXPECT_GT(cv::norm(s.image_a, original.image_a, cv::NORM_L1) / s.image_a.total(), 0.5);
      EXPECT_GT(cv::norm(s.image_b, original.image_b, cv::NORM_L1) / s.image_b.total(), 0.5);
      expect_same(s, original, /*images=*/false);
    }
    expect_same(original, kept);  // the shared buffers were not written
  }
}

TEST(Photometric, ShadowsOnlyDarken) {
  const PairSample original = random_sample(CV_8UC3);
  PairSample s = original;
  std::mt19937 rng(5);
  photometric(s, only(&PhotometricOptions::shadow), rng);
  cv::Mat brighter = s.image_a > original.image_a;
  EXPECT_EQ(cv::countNonZero(brighter.reshape(1)), 0);
  EXPECT_LT(cv::mean(s.image_a)[0], cv::mean(original.image_a)[0]);
}

TEST(Augment, SameSeedGivesTheSameSampleAndAnotherSeedAnother) {
  AugmentOptions options;
  options.mirror_probability = options.rotation_probability = 1;
  for (RandomEffect* e :
       {&options.photometric.brightness, &options.photometric.contrast, &options.photometric.gamma,
        &options.photometric.noise, &options.photometric.blur, &options.photometric.shadow})
    e->probability = 1;
  PairSample original = random_sample(CV_8UC3);
  original.camera.dist = {};  // the rotation needs an undistorted camera
  const PairSample kept = deep_copy(original);
  PairSample first = original, second = original, third = original;
  std::mt19937 rng_first(42), rng_second(42), rng_third(43);
  augment(first, options, rng_first);
  augment(second, options, rng_second);
  augment(third, options, rng_third);
  expect_same(first, second);
  EXPECT_FALSE(same_bytes(first.image_a, third.image_a));
  EXPECT_FALSE(same_pose(first.target, third.target));
  expect_same(original, kept);
}

TEST(Mirror, TwiceIsTheIdentityExactly) {
  const PairSample original = random_sample(CV_8UC3);
  const PairSample kept = deep_copy(original);
  PairSample s = original;
  mirror(s);
  EXPECT_FALSE(same_bytes(s.image_a, original.image_a));
  EXPECT_NE(s.camera.cx, original.camera.cx);
  EXPECT_EQ(s.camera.dist[3], -original.camera.dist[3]);
  mirror(s);
  expect_same(s, original);
  expect_same(original, kept);
}

TEST(Mirror, FlowIsNegatedInXAtTheMirroredPixel) {
  const PairSample original = random_sample(CV_8UC1);
  PairSample s = original;
  mirror(s);
  const int w = original.flow.cols;
  for (int v = 0; v < original.flow.rows; v += 5) {
    for (int u = 7; u < w; u += 3) {
      const cv::Vec2f f = original.flow.at<cv::Vec2f>(v, u);
      EXPECT_EQ(s.flow.at<cv::Vec2f>(v, w - 1 - u), cv::Vec2f(-f[0], f[1]));
      EXPECT_EQ(s.depth_a.at<float>(v, w - 1 - u), original.depth_a.at<float>(v, u));
    }
  }
}

TEST(AugmentOptions, ValidateNamesTheBadOption) {
  using testing::expect_input_error;
  const auto rejects = [](auto change, const std::string& name) {
    AugmentOptions options;
    change(options);
    expect_input_error([&] { options.validate(); }, {name});
  };
  rejects([](AugmentOptions& o) { o.mirror_probability = 1.5; }, "mirror_probability");
  rejects([](AugmentOptions& o) { o.rotation_probability = -0.1; }, "rotation_probability");
  rejects([](AugmentOptions& o) { o.rotation.max_degrees = 45; }, "rotation.max_degrees");
  rejects([](AugmentOptions& o) { o.rotation.max_degrees = std::nan(""); }, "rotation.max_degrees");
  rejects([](AugmentOptions& o) { o.photometric.gamma.min = 2; }, "photometric.gamma.min");
  rejects([](AugmentOptions& o) { o.photometric.gamma.min = 0; }, "photometric.gamma");
  rejects([](AugmentOptions& o) { o.photometric.noise.min = -1; }, "photometric.noise");
  rejects([](AugmentOptions& o) { o.photometric.blur.probability = 2; },
          "photometric.blur.probability");
  rejects([](AugmentOptions& o) { o.photometric.shadow.max = 1.5; }, "photometric.shadow");
  rejects([](AugmentOptions& o) { o.photometric.contrast.max = INFINITY; },
          "photometric.contrast.max");
  rejects([](AugmentOptions& o) { o.photometric.max_shadows = 0; }, "photometric.max_shadows");
  EXPECT_NO_THROW(AugmentOptions{}.validate());
  // The augmentations check their options too.
  PairSample s = random_sample(CV_8UC1);
  std::mt19937 rng(1);
  PhotometricOptions bad;
  bad.brightness.min = 1;
  expect_input_error([&] { photometric(s, bad, rng); }, {"photometric.brightness"});
}

TEST(PairSample, ValidateNamesTheMismatchedField) {
  using testing::expect_input_error;
  const auto rejects = [](auto change, const std::string& field) {
    PairSample s = random_sample(CV_8UC3);
    change(s);
    expect_input_error([&] { mirror(s); }, {"mirror", field});
  };
  rejects([](PairSample& s) { s.image_b = cv::Mat(64, 96, CV_8UC1, cv::Scalar(0)); }, "image_b");
  rejects([](PairSample& s) { s.depth_b = cv::Mat(64, 95, CV_32F, cv::Scalar(0)); }, "depth_b");
  rejects([](PairSample& s) { s.flow = cv::Mat(64, 96, CV_32FC1, cv::Scalar(0)); }, "flow");
  rejects([](PairSample& s) { s.image_a = cv::Mat(64, 96, CV_16UC1, cv::Scalar(0)); }, "image_a");
  rejects([](PairSample& s) { s.camera.width = 100; }, "image_a");
  rejects([](PairSample& s) { s.target.t.x() = NAN; }, "target");
}

}  // namespace
}  // namespace matchloc::stage2
