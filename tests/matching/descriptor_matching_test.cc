#include "matching/descriptor_matching.h"

#include <gtest/gtest.h>

#include <opencv2/features2d.hpp>
#include <set>
#include <stdexcept>

namespace matchloc {
namespace {

using MatchSet = std::set<std::pair<int, int>>;

// The ratio test and the mutual check done the plain way, with OpenCV's brute-force matcher.
MatchSet reference_matches(const cv::Mat& a, const cv::Mat& b, int norm, float ratio, bool mutual) {
  cv::BFMatcher matcher(norm);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(a, b, knn, 2);
  std::vector<cv::DMatch> back;
  matcher.match(b, a, back);
  MatchSet matches;
  for (const auto& pair : knn) {
    const bool unique = pair[0].distance < ratio * pair[1].distance;
    if (unique && (!mutual || back[pair[0].trainIdx].trainIdx == pair[0].queryIdx))
      matches.insert({pair[0].queryIdx, pair[0].trainIdx});
  }
  return matches;
}

MatchSet as_set(const std::vector<DescriptorMatch>& matches) {
  MatchSet set;
  for (const DescriptorMatch& m : matches) set.insert({m.a, m.b});
  return set;
}

// A few entries of a descriptor changed (bytes of a binary one), which keeps it nearest to the
// original among random descriptors.
cv::Mat changed(const cv::Mat& row, int entries, cv::RNG& rng) {
  cv::Mat copy = row.clone();
  for (int k = 0; k < entries; ++k) {
    const int col = rng.uniform(0, row.cols);
    if (row.type() == CV_32F)
      copy.at<float>(col) += 20.f;
    else
      copy.at<uchar>(col) ^= 0x11;
  }
  return copy;
}

// b: every other row of a, changed a little, in a shuffled order among unrelated rows; every
// fourth row of a also has a more changed twin in a, whose nearest neighbour in b is not mutual.
// More rows than one block of the matcher.
void random_pair(int type, cv::Mat& a, cv::Mat& b) {
  cv::RNG rng(7);
  a.create(700, type == CV_32F ? 128 : 32, type);
  b.create(900, a.cols, type);
  rng.fill(a, cv::RNG::UNIFORM, 0, 255);
  rng.fill(b, cv::RNG::UNIFORM, 0, 255);
  for (int i = 0; i < a.rows; i += 2) {
    changed(a.row(i), 3, rng).copyTo(b.row((i * 7) % b.rows));
    if (i % 4 == 0) changed(a.row(i), 6, rng).copyTo(a.row(i + 1));
  }
}
class BothDistances : public ::testing::TestWithParam<int> {};

TEST_P(BothDistances, AgreeWithBruteForce) {
  const int type = GetParam();
  cv::Mat a, b;
  random_pair(type, a, b);
  const int norm = type == CV_32F ? cv::NORM_L2 : cv::NORM_HAMMING;
  const auto matches = match_descriptors(a, b, {0.8f, true});
  const MatchSet expected = reference_matches(a, b, norm, 0.8f, true);
  EXPECT_EQ(as_set(matches), expected);
  EXPECT_GE(expected.size(), 300u);  // the planted pairs (350) are found
  const MatchSet one_way = reference_matches(a, b, norm, 0.8f, false);
  EXPECT_EQ(as_set(match_descriptors(a, b, {0.8f, false})), one_way);
  EXPECT_GE(one_way.size(), expected.size() + 100);  // the twins (175) are not mutual
  for (const DescriptorMatch& m : matches) {
    EXPECT_GT(m.confidence, 0.5f);  // above 0.5: passed the ratio test
    EXPECT_LE(m.confidence, 1.f);
  }
}

INSTANTIATE_TEST_SUITE_P(FloatAndBinary, BothDistances, ::testing::Values(CV_32F, CV_8U));

TEST(DescriptorMatching, MutualCheckAndRatioTest) {
  // a0 and a1 both have b0 nearest; only a0 is b0's nearest. a2 sits halfway between b1 and b2.
  const cv::Mat a = (cv::Mat_<float>(3, 2) << 0, 0, 1, 0, 10, 5);
  const cv::Mat b = (cv::Mat_<float>(3, 2) << 0, 0.5f, 10, 0, 10, 10);
  const auto mutual = as_set(match_descriptors(a, b, {0.8f, true}));
  EXPECT_EQ(mutual, (MatchSet{{0, 0}}));
  const auto one_way = as_set(match_descriptors(a, b, {0.8f, false}));
  EXPECT_EQ(one_way, (MatchSet{{0, 0}, {1, 0}}));
  const auto loose = as_set(match_descriptors(a, b, {1.f, false}));
  EXPECT_EQ(loose.count({2, 1}) + loose.count({2, 2}), 0u) << "a tie is never unique";
}

TEST(DescriptorMatching, ConfidenceFollowsTheRatio) {
  // d1 = 1, d2 = 4: ratio 0.25 -> 1 - 0.5 * 0.25 / 0.8.
  const cv::Mat a = (cv::Mat_<float>(1, 1) << 0);
  const cv::Mat b = (cv::Mat_<float>(2, 1) << 1, 4);
  const auto matches = match_descriptors(a, b, {0.8f, true});
  ASSERT_EQ(matches.size(), 1u);
  EXPECT_NEAR(matches[0].confidence, 1.f - 0.5f * 0.25f / 0.8f, 1e-6);
}

TEST(DescriptorMatching, TooFewDescriptorsGiveNoMatches) {
  const cv::Mat one = cv::Mat::zeros(1, 32, CV_8U), many = cv::Mat::zeros(5, 32, CV_8U);
  EXPECT_TRUE(match_descriptors(many, one, {}).empty());
  EXPECT_TRUE(match_descriptors(cv::Mat(), many, {}).empty());
}

TEST(DescriptorMatching, RejectsMismatchedDescriptors) {
  const cv::Mat binary = cv::Mat::zeros(5, 32, CV_8U), real = cv::Mat::zeros(5, 32, CV_32F);
  EXPECT_THROW(match_descriptors(binary, real, {}), std::invalid_argument);
  EXPECT_THROW(match_descriptors(binary, cv::Mat::zeros(5, 61, CV_8U), {}), std::invalid_argument);
  EXPECT_THROW(match_descriptors(cv::Mat::zeros(5, 8, CV_64F), cv::Mat::zeros(5, 8, CV_64F), {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace matchloc
