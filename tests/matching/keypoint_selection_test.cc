#include "matching/keypoint_selection.h"

#include <gtest/gtest.h>

#include <set>

namespace matchloc {
namespace {

TEST(SpreadKeypoints, EveryCellBeforeAnySecond) {
  std::vector<cv::KeyPoint> keypoints;
  // 500 strong keypoints crowd the top-left cell; ten weak ones sit alone in other cells.
  for (int i = 0; i < 500; ++i)
    keypoints.emplace_back(cv::Point2f(float(i % 30), float(i / 30)), 7.f, -1.f, 100.f + i);
  for (int c = 1; c <= 10; ++c)
    keypoints.emplace_back(cv::Point2f(32.f * c + 5, 40.f), 7.f, -1.f, 1.f);

  const auto kept = spread_keypoints(keypoints, 20, 32);
  ASSERT_EQ(kept.size(), 20u);
  std::set<int> cells;
  int crowded = 0;
  for (const cv::KeyPoint& k : kept) {
    cells.insert(int(k.pt.x) / 32 + 100 * (int(k.pt.y) / 32));
    crowded += k.pt.x < 32 && k.pt.y < 32;
  }
  EXPECT_EQ(cells.size(), 11u);  // all the lonely keypoints and the crowded cell
  EXPECT_EQ(crowded, 10);
  // The crowded cell gives its strongest.
  for (const cv::KeyPoint& k : kept) {
    if (k.pt.x < 32 && k.pt.y < 32) {
      EXPECT_GE(k.response, 100.f + 490);
    }
  }
}

TEST(SpreadKeypoints, KeepsAllWhenThereAreFewEnough) {
  const std::vector<cv::KeyPoint> keypoints{{{1, 1}, 7}, {{2, 2}, 7}};
  EXPECT_EQ(spread_keypoints(keypoints, 5, 32).size(), 2u);
}

}  // namespace
}  // namespace matchloc
