#include "eval/plot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "support/shared_data.h"

namespace matchloc::eval {
namespace {

Trajectory loop(std::size_t n, double radius, double wobble) {
  Trajectory trajectory;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 2 * 3.14159265358979 * i / n;
    Pose pose;
    pose.t = Eigen::Vector3d(radius * std::sin(a) + wobble * std::sin(5 * a), 0.5,
                             radius * (1 - std::cos(a)) * 1.6);
    trajectory.poses.push_back(pose);
    trajectory.stamps.push_back(static_cast<double>(i));
  }
  return trajectory;
}

int pixels_of(const cv::Mat& image, const PlotOptions::Bgr& colour) {
  int count = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
      count += p[0] == colour[0] && p[1] == colour[1] && p[2] == colour[2];
    }
  }
  return count;
}

TEST(TrajectoryPlot, WritesAPngOfTheRequestedSizeWithBothPaths) {
  const auto dir = matchloc::testing::temp_dir("eval-plot");
  const std::string path = (dir / "trajectory.png").string();
  const Trajectory truth = loop(60, 40, 0), estimate = loop(60, 38, 3);
  PlotOptions options;
  options.width = 900;
  options.height = 700;
  write_trajectory_plot(path, estimate, &truth, {20, 41}, options);
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 900);
  EXPECT_EQ(image.rows, 700);
  // Each path is hundreds of pixels long; its centre pixels hold the exact colour.
  EXPECT_GT(pixels_of(image, options.estimate_colour), 300);
  EXPECT_GT(pixels_of(image, options.ground_truth_colour), 300);
  EXPECT_GT(pixels_of(image, options.gap_colour), 10);

  const std::string alone = (dir / "estimate-only.png").string();
  write_trajectory_plot(alone, estimate, nullptr, {}, options);
  const cv::Mat only = cv::imread(alone, cv::IMREAD_COLOR);
  EXPECT_GT(pixels_of(only, options.estimate_colour), 300);
  EXPECT_EQ(pixels_of(only, options.ground_truth_colour), 0);
  EXPECT_EQ(pixels_of(only, options.gap_colour), 0);
}

TEST(TrajectoryPlot, TheXyPlaneShowsWhatXzHides) {
  const auto dir = matchloc::testing::temp_dir("eval-plot-plane");
  Trajectory vertical;  // moves along y only: a point in the x-z view, a line in x-y
  for (int i = 0; i < 10; ++i) {
    vertical.poses.push_back(Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 10.0 * i, 0)});
  }
  PlotOptions options;
  const std::string xz = (dir / "xz.png").string(), xy = (dir / "xy.png").string();
  write_trajectory_plot(xz, vertical, nullptr, {}, options);
  options.plane = parse_plot_plane("xy");
  write_trajectory_plot(xy, vertical, nullptr, {}, options);
  EXPECT_GT(pixels_of(cv::imread(xy), options.estimate_colour),
            5 * pixels_of(cv::imread(xz), options.estimate_colour));
  EXPECT_THROW(parse_plot_plane("yz"), InputError);
}

// Where an exact colour lies in rows [top, bottom): count and centroid.
struct Blob {
  int count = 0;
  cv::Point2d centre;
};
Blob blob_of(const cv::Mat& image, const PlotOptions::Bgr& colour, int top, int bottom) {
  Blob blob;
  for (int y = std::max(top, 0); y < std::min(bottom, image.rows); ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
      if (p[0] != colour[0] || p[1] != colour[1] || p[2] != colour[2]) continue;
      ++blob.count;
      blob.centre += cv::Point2d(x, y);
    }
  }
  if (blob.count > 0) blob.centre /= blob.count;
  return blob;
}

TEST(TrajectoryPlot, MarksThePosesWhosePairTookAHeuristic) {
  const auto dir = matchloc::testing::temp_dir("eval-plot-marks");
  Trajectory line;  // 100 m along x in 10 m steps: a horizontal line across the plot
  for (int i = 0; i <= 10; ++i)
    line.poses.push_back(Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(10.0 * i, 0, 0)});
  PlotOptions options;
  const std::string plain = (dir / "plain.png").string(), marked = (dir / "marked.png").string();
  write_trajectory_plot(plain, line, nullptr, {}, options);
  options.marks = {{3, PlotMarkKind::rotation_heuristic}, {7, PlotMarkKind::assumed_length}};
  write_trajectory_plot(marked, line, nullptr, {}, options);
  const cv::Mat without = cv::imread(plain), image = cv::imread(marked);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(pixels_of(without, options.rotation_mark_colour), 0);
  EXPECT_EQ(pixels_of(without, options.length_mark_colour), 0);

  // The line's row, its end (pose 10) and its start (pose 0, the centre of the start marker:
  // the columns where the estimate's colour is more than the line's few pixels high).
  std::vector<int> per_row(image.rows, 0);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
      per_row[y] += p[0] == options.estimate_colour[0] && p[1] == options.estimate_colour[1] &&
                    p[2] == options.estimate_colour[2];
    }
  }
  const int row =
      static_cast<int>(std::max_element(per_row.begin(), per_row.end()) - per_row.begin());
  const int top = row - 30, bottom = row + 30;  // the band around the line, clear of the legend
  int end = 0;
  double start = 0;
  int start_columns = 0;
  for (int x = 0; x < image.cols; ++x) {
    int high = 0;
    for (int y = top; y < bottom; ++y) {
      const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
      high += p[0] == options.estimate_colour[0] && p[1] == options.estimate_colour[1] &&
              p[2] == options.estimate_colour[2];
    }
    if (high > 0) end = x;
    if (high > 4) {
      start += x;
      ++start_columns;
    }
  }
  ASSERT_GT(start_columns, 0);
  start /= start_columns;
  const double metre = (end - start) / 100.0;  // pixels
  ASSERT_GT(metre, 5);

  // Each mark, in its own colour, centred on its pose within 2 px, and nowhere else on the line;
  // the legend holds one more of each.
  const Blob cross = blob_of(image, options.rotation_mark_colour, top, bottom);
  const Blob dot = blob_of(image, options.length_mark_colour, top, bottom);
  EXPECT_GT(cross.count, 10);
  EXPECT_GT(dot.count, 10);
  EXPECT_NEAR(cross.centre.x, start + 30 * metre, 2);
  EXPECT_NEAR(cross.centre.y, row, 2);
  EXPECT_NEAR(dot.centre.x, start + 70 * metre, 2);
  EXPECT_NEAR(dot.centre.y, row, 2);
  EXPECT_GT(pixels_of(image, options.rotation_mark_colour), cross.count);
  EXPECT_GT(pixels_of(image, options.length_mark_colour), dot.count);
}

TEST(TrajectoryPlot, BadInput) {
  const Trajectory estimate = loop(10, 5, 0);
  EXPECT_THROW(write_trajectory_plot("/nonexistent/dir/plot.png", estimate, nullptr, {}, {}),
               InputError);
  const auto dir = matchloc::testing::temp_dir("eval-plot-bad");
  EXPECT_THROW(write_trajectory_plot((dir / "plot.png").string(), Trajectory{}, nullptr, {}, {}),
               InputError);
  Trajectory broken = estimate;
  broken.poses[3].t.x() = std::nan("");
  EXPECT_THROW(write_trajectory_plot((dir / "plot.png").string(), broken, nullptr, {}, {}),
               InputError);
  EXPECT_THROW(write_trajectory_plot((dir / "plot.png").string(), estimate, nullptr, {9}, {}),
               std::invalid_argument);
  PlotOptions marked;
  marked.marks = {{10, PlotMarkKind::assumed_length}};
  EXPECT_THROW(write_trajectory_plot((dir / "plot.png").string(), estimate, nullptr, {}, marked),
               std::invalid_argument);
}

}  // namespace
}  // namespace matchloc::eval
