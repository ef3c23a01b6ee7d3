// The benchmarks' pair sets: SuperGlue pair lists read back exactly what they say, malformed
// lines are named by file and line, and EXIF-style rotations are undone point for point.
#include "pair_sets.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "support/input_error.h"
#include "support/shared_data.h"

namespace matchloc::bench {
namespace {

std::string superglue_line(const PairSet& set, const PosePair& pair) {
  const auto name = [&](std::size_t image) {
    return std::filesystem::path(set.images[image].path).filename().string();
  };
  const auto intrinsics = [](const Camera& c) {
    char text[256];
    std::snprintf(text, sizeof text, "%.17g 0 %.17g 0 %.17g %.17g 0 0 1", c.fx, c.cx, c.fy, c.cy);
    return std::string(text);
  };
  std::string line = name(pair.first) + " " + name(pair.second) + " 0 0 " +
                     intrinsics(set.images[pair.first].camera) + " " +
                     intrinsics(set.images[pair.second].camera);
  const Eigen::Matrix4d T = pair.second_from_first.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      char number[32];
      std::snprintf(number, sizeof number, " %.17g", T(r, c));
      line += number;
    }
  return line;
}

std::filesystem::path write_list(const std::string& name, const std::string& text) {
  const auto path = testing::temp_dir(name) / "pairs.txt";
  std::ofstream(path) << text;
  return path;
}

TEST(SuperGluePairs, ReadBackTheKittiPairsTheyWereWrittenFrom) {
  MATCHLOC_REQUIRE_SHARED("data/kitti/sequences/07/image_0/000020.png");
  const std::string folder = testing::shared_path("data/kitti").string();
  const PairSet kitti = sequence_pairs("kitti", folder, io::InputFormat::kitti, 10);
  ASSERT_GE(kitti.pairs.size(), 5u);
  std::string list = "# five KITTI pairs\n\n";
  for (std::size_t p = 0; p < 5; ++p) list += superglue_line(kitti, kitti.pairs[p]) + "\n";
  const std::string images = std::filesystem::path(kitti.images[0].path).parent_path().string();

  const PairSet read = superglue_pairs(write_list("superglue-kitti", list).string(), images);
  ASSERT_EQ(read.pairs.size(), 5u);
  EXPECT_EQ(read.images.size(), 10u);  // pairs i -> i + 10 for i < 5 share no image
  for (std::size_t p = 0; p < 5; ++p) {
    const PosePair &want = kitti.pairs[p], &got = read.pairs[p];
    EXPECT_TRUE(
        std::filesystem::equivalent(read.images[got.first].path, kitti.images[want.first].path));
    EXPECT_TRUE(
        std::filesystem::equivalent(read.images[got.second].path, kitti.images[want.second].path));
    const Camera &a = read.images[got.first].camera, &b = kitti.images[want.first].camera;
    EXPECT_EQ(a.fx, b.fx);
    EXPECT_EQ(a.fy, b.fy);
    EXPECT_EQ(a.cx, b.cx);
    EXPECT_EQ(a.cy, b.cy);
    EXPECT_LT((got.second_from_first.matrix() - want.second_from_first.matrix()).norm(), 1e-12);
  }
  double step_sum = 0;
  for (std::size_t p = 0; p < 5; ++p) step_sum += kitti.pairs[p].second_from_first.t.norm();
  EXPECT_NEAR(read.mean_step_m(), step_sum / 5, 1e-9);
}

TEST(SuperGluePairs, MalformedLinesAreNamedByFileAndLine) {
  const auto folder = testing::temp_dir("superglue-bad");
  cv::imwrite((folder / "a.png").string(), cv::Mat(4, 6, CV_8U, cv::Scalar(9)));
  cv::imwrite((folder / "b.png").string(), cv::Mat(4, 6, CV_8U, cv::Scalar(9)));
  const std::string K = "500 0 3 0 500 2 0 0 1";
  const std::string identity = "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1";
  const std::string good = "a.png b.png 0 0 " + K + " " + K + " " + identity;
  EXPECT_EQ(superglue_pairs(write_list("superglue-good", good + "\n").string(), folder.string())
                .pairs.size(),
            1u);
  const std::pair<std::string, std::string> cases[] = {
      {"a.png b.png 0 0 " + K + " " + identity, "fields"},
      {"a.png b.png 0 0 500 1 3 0 500 2 0 0 1 " + K + " " + identity, "pinhole"},
      {"a.png b.png 0 0 " + K + " " + K + " 2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1", "rigid"},
      {"a.png b.png 5 0 " + K + " " + K + " " + identity, "rotation"},
      {"a.png c.png 0 0 " + K + " " + K + " " + identity, "c.png"},
      {"a.png b.png 0 0 " + K + " " + K + " 1 0 0 x 0 1 0 0 0 0 1 0 0 0 0 1", "T_0to1"},
  };
  for (const auto& [line, expected] : cases) {
    const auto list = write_list("superglue-bad-line", good + "\n" + line + "\n");
    SCOPED_TRACE(line);
    testing::expect_input_error([&] { superglue_pairs(list.string(), folder.string()); },
                                {list.string() + ":2", expected});
  }
  EXPECT_THROW(
      superglue_pairs(write_list("superglue-empty", "# nothing\n").string(), folder.string()),
      InputError);
}

TEST(PairImages, UnrotateTakesEachTurnedPixelBackToWhereItWasStored) {
  const auto folder = testing::temp_dir("pair-rotation");
  cv::Mat stored(5, 7, CV_8U);  // every pixel a different value
  for (int y = 0; y < stored.rows; ++y)
    for (int x = 0; x < stored.cols; ++x) stored.at<uchar>(y, x) = static_cast<uchar>(10 * y + x);
  const std::string path = (folder / "stored.png").string();
  ASSERT_TRUE(cv::imwrite(path, stored));
  for (int rotation = 0; rotation < 4; ++rotation) {
    cv::Size size;
    const cv::Mat upright = load_upright({path, rotation, Camera{}}, size);
    EXPECT_EQ(size, stored.size());
    EXPECT_EQ(upright.size(), rotation % 2 ? cv::Size(5, 7) : cv::Size(7, 5)) << rotation;
    for (int y = 0; y < upright.rows; ++y)
      for (int x = 0; x < upright.cols; ++x) {
        const cv::Point2f back = unrotate(cv::Point2f(x, y), rotation, size);
        ASSERT_EQ(upright.at<uchar>(y, x), stored.at<uchar>(cvRound(back.y), cvRound(back.x)))
            << "rotation " << rotation << " at " << x << ", " << y;
      }
  }
}

}  // namespace
}  // namespace matchloc::bench
