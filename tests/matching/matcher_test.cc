#include "matchers/factory.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/error.h"
#include "matching/allocator.h"

namespace matchloc {
namespace {

// Texture at several scales, so that every detector finds corners and blobs.
cv::Mat textured_image(cv::Size size, int seed) {
  cv::RNG rng(seed);
  cv::Mat sum = cv::Mat::zeros(size, CV_32F);
  for (int cell : {32, 12, 4}) {
    cv::Mat coarse(size.height / cell + 2, size.width / cell + 2, CV_32F), fine;
    rng.fill(coarse, cv::RNG::UNIFORM, 0.f, 1.f);
    cv::resize(coarse, fine, size, 0, 0, cv::INTER_CUBIC);
    sum += fine;
  }
  cv::Mat image;
  cv::normalize(sum, sum, 0, 255, cv::NORM_MINMAX);
  sum.convertTo(image, CV_8U);
  return image;
}

// A small rotation, zoom and shift, as between two frames of a turning, advancing camera.
cv::Matx33d camera_warp(cv::Size size) {
  const cv::Matx23d affine =
      cv::getRotationMatrix2D(cv::Point2f(size.width / 2.f, size.height / 2.f), 3.0, 1.05);
  return {affine(0, 0),
          affine(0, 1),
          affine(0, 2) + 14.0,
          affine(1, 0),
          affine(1, 1),
          affine(1, 2) - 6.0,
          0,
          0,
          1};
}

cv::Point2f apply(const cv::Matx33d& H, cv::Point2f p) {
  const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1.0);
  return {static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2])};
}

// The share of matches that land within tolerance of where the warp puts them.
double share_consistent(const std::vector<Match>& matches, const cv::Matx33d& H, float tolerance,
                        float min_confidence = 0.f) {
  int used = 0, good = 0;
  for (const Match& m : matches) {
    if (m.confidence < min_confidence) continue;
    ++used;
    good += cv::norm(apply(H, m.a) - m.b) < tolerance;
  }
  return used ? static_cast<double>(good) / used : 0.0;
}

const cv::Size kSize(640, 360);
// The matchers without learned weights (the learned ones have their own tests in tests/deep).
const std::vector<std::string> kClassical = {"sift", "orb", "akaze", "dis"};

struct Expectation {
  std::string matcher;
  float tolerance_px;  // keypoint precision of the detector
  int min_matches;
};

class EachMatcher : public ::testing::TestWithParam<Expectation> {};

TEST_P(EachMatcher, MatchesFollowAKnownWarp) {
  const Expectation e = GetParam();
  const auto matcher = make_matcher(e.matcher);
  EXPECT_EQ(matcher->name(), e.matcher);
  const cv::Mat a = textured_image(kSize, 1);
  const cv::Matx33d H =
      e.matcher == "dis" ? cv::Matx33d(1, 0, 9.5, 0, 1, -4.25, 0, 0, 1) : camera_warp(kSize);
  cv::Mat b;
  cv::warpPerspective(a, b, H, kSize, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const auto matches = matcher->match(*matcher->prepare(a, {}), *matcher->prepare(b, {}));
  ASSERT_GE(static_cast<int>(matches.size()), e.min_matches);
  // The confident matches are right; dis's low-confidence ones are its occluded border.
  EXPECT_GE(share_consistent(matches, H, e.tolerance_px, 0.5f), 0.95);
  for (const Match& m : matches) {
    EXPECT_GE(m.confidence, 0.f);
    EXPECT_LE(m.confidence, 1.f);
  }
}

INSTANTIATE_TEST_SUITE_P(Classical, EachMatcher,
                         ::testing::Values(Expectation{"sift", 1.5f, 300},
                                           Expectation{"orb", 3.f, 300},
                                           Expectation{"akaze", 2.f, 300},
                                           Expectation{"dis", 1.f, 2000}),
                         [](const auto& info) { return info.param.matcher; });

class MaskedMatcher : public ::testing::TestWithParam<std::string> {};

TEST_P(MaskedMatcher, NoFeatureOrMatchInTheMaskedArea) {
  const auto matcher = make_matcher(GetParam());
  const cv::Mat a = textured_image(kSize, 2);
  cv::Mat b;
  cv::warpAffine(a, b, cv::Matx23d(1, 0, 6, 0, 1, 3), kSize, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  // The lower third is the vehicle's own body in one image, the left quarter in the other.
  cv::Mat mask_a(kSize, CV_8U, cv::Scalar(255)), mask_b(kSize, CV_8U, cv::Scalar(255));
  mask_a.rowRange(2 * kSize.height / 3, kSize.height).setTo(0);
  mask_b.colRange(0, kSize.width / 4).setTo(0);

  const auto features_a = matcher->prepare(a, mask_a), features_b = matcher->prepare(b, mask_b);
  ASSERT_GT(features_a->locations().size(), 100u);
  const auto masked = [](const cv::Mat& mask, cv::Point2f p) {
    return mask.at<uchar>(cvRound(p.y), cvRound(p.x)) == 0;
  };
  for (const cv::Point2f& p : features_a->locations()) ASSERT_FALSE(masked(mask_a, p)) << p;
  for (const cv::Point2f& p : features_b->locations()) ASSERT_FALSE(masked(mask_b, p)) << p;
  const auto matches = matcher->match(*features_a, *features_b);
  ASSERT_GT(matches.size(), 50u);
  for (const Match& m : matches) {
    ASSERT_FALSE(masked(mask_a, m.a)) << m.a;
    ASSERT_FALSE(masked(mask_b, m.b)) << m.b;
  }
}

INSTANTIATE_TEST_SUITE_P(Classical, MaskedMatcher, ::testing::ValuesIn(kClassical));

TEST(Dis, FollowsALargeShiftAsInATurn) {
  const auto matcher = make_matcher("dis");
  const cv::Mat a = textured_image(kSize, 3);
  const cv::Matx33d H(1, 0, -160, 0, 1, 2, 0, 0, 1);  // a quarter of the width
  cv::Mat b;
  cv::warpPerspective(a, b, H, kSize, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const auto matches = matcher->match(*matcher->prepare(a, {}), *matcher->prepare(b, {}));
  int confident = 0;
  for (const Match& m : matches) confident += m.confidence >= 0.5f;
  EXPECT_GE(confident, 1500);
  EXPECT_GE(share_consistent(matches, H, 1.f, 0.5f), 0.95);
}

TEST(Allocator, KeepsFreedMemoryWithGlibc) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "skipped: AddressSanitizer replaces malloc, so mallopt has no effect";
#elif defined(__GLIBC__)
  EXPECT_TRUE(keep_freed_memory_for_reuse());
#else
  EXPECT_FALSE(keep_freed_memory_for_reuse());
#endif
}

TEST(MatcherFactory, NamesTheDefaultFirst) {
  const std::vector<std::string> names = matcher_names();
  ASSERT_GE(names.size(), kClassical.size());
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 4), kClassical);
}

TEST(MatcherFactory, UnknownNameListsTheKnownOnes) {
  try {
    make_matcher("superglue");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("superglue"), std::string::npos);
    EXPECT_NE(message.find("sift, orb, akaze, dis"), std::string::npos);
  }
}

TEST(MatcherFactory, RejectsBadOptions) {
  for (const auto& change : std::vector<void (*)(MatcherOptions&)>{
           [](MatcherOptions& o) { o.max_features = -1; }, [](MatcherOptions& o) { o.ratio = 0.f; },
           [](MatcherOptions& o) { o.ratio = 1.5f; },
           [](MatcherOptions& o) { o.dense_grid_step = 0; },
           [](MatcherOptions& o) { o.fb_tolerance_px = -1.f; }}) {
    MatcherOptions options;
    change(options);
    EXPECT_THROW(make_matcher("sift", options), InputError);
  }
}

TEST(MatcherFactory, MaxFeaturesCapsTheSparseDetectors) {
  MatcherOptions options;
  options.max_features = 150;
  const cv::Mat image = textured_image(kSize, 4);
  for (const std::string name : {"sift", "orb"}) {
    const auto features = make_matcher(name, options)->prepare(image, {});
    EXPECT_LE(features->locations().size(), 150u) << name;
    EXPECT_GE(features->locations().size(), 100u) << name;
  }
}

TEST(Matchers, RejectWrongImagesAndForeignFeatures) {
  const cv::Mat gray = textured_image(kSize, 5);
  cv::Mat color, wrong_mask(kSize.height / 2, kSize.width, CV_8U, cv::Scalar(255));
  cv::cvtColor(gray, color, cv::COLOR_GRAY2BGR);
  const auto dis = make_matcher("dis");
  const auto dis_features = dis->prepare(gray, {});
  for (const std::string& name : kClassical) {
    const auto matcher = make_matcher(name);
    EXPECT_THROW(matcher->prepare(cv::Mat(), {}), std::invalid_argument) << name;
    EXPECT_THROW(matcher->prepare(color, {}), std::invalid_argument) << name;
    EXPECT_THROW(matcher->prepare(gray, wrong_mask), std::invalid_argument) << name;
    if (name == "dis") continue;
    const auto features = matcher->prepare(gray, {});
    EXPECT_THROW(matcher->match(*features, *dis_features), std::invalid_argument) << name;
  }
  const auto sift_features = make_matcher("sift")->prepare(gray, {});
  EXPECT_THROW(dis->match(*dis_features, *sift_features), std::invalid_argument);
}

TEST(Matchers, FeaturelessImagesGiveNoMatches) {
  const cv::Mat flat(kSize, CV_8U, cv::Scalar(128)), textured = textured_image(kSize, 6);
  for (const std::string name : {"sift", "orb", "akaze"}) {
    const auto matcher = make_matcher(name);
    EXPECT_TRUE(
        matcher->match(*matcher->prepare(flat, {}), *matcher->prepare(textured, {})).empty())
        << name;
  }
}

}  // namespace
}  // namespace matchloc
