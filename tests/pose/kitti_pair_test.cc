// One real pair of ../shared's KITTI 07 at 1 Hz through sift and the essential matrix.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "matchers/factory.h"
#include "pose/two_view.h"
#include "support/shared_data.h"
#include "synthetic_views.h"

namespace matchloc {
namespace {

Pose kitti_pose(int frame) {
  std::ifstream in(::matchloc::testing::shared_path("data/kitti/poses/07.txt"));
  std::string line;
  for (int i = 0; i <= frame; ++i) std::getline(in, line);
  std::istringstream row(line);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int k = 0; k < 12; ++k) row >> T(k / 4, k % 4);
  return Pose::from_matrix(T);
}

cv::Mat kitti_image(const std::string& name) {
  return cv::imread(
      ::matchloc::testing::shared_path("data/kitti/sequences/07/image_0/" + name).string(),
      cv::IMREAD_GRAYSCALE);
}

TEST(KittiPair, SiftRecoversTheMotionOfOneSecond) {
  MATCHLOC_REQUIRE_SHARED("data/kitti/sequences/07/image_0/000030.png");
  MATCHLOC_REQUIRE_SHARED("data/kitti/poses/07.txt");
  // Frames 20 -> 30: the car turns by about 0.5 rad.
  const auto matcher = make_matcher("sift");
  const auto a = matcher->prepare(kitti_image("000020.png"), {});
  const auto b = matcher->prepare(kitti_image("000030.png"), {});
  const TwoViewResult result =
      estimate_two_view(matcher->match(*a, *b), testing::kitti_camera(), TwoViewOptions{});
  const Pose truth = kitti_pose(30).inverse() * kitti_pose(20);
  ASSERT_TRUE(result.geometry);
  ASSERT_EQ(result.geometry->model, GeometryModel::essential);
  EXPECT_GT(rotation_angle(truth.R), 0.3);
  // The benchmark's mean over all 150 pairs is about 0.0022 rad.
  EXPECT_LT(testing::rotation_error(result.geometry->R, truth.R), 0.01);
  EXPECT_LT(testing::direction_error(result.geometry->direction, truth.t), 0.1);
}

}  // namespace
}  // namespace matchloc
