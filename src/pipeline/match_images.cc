#include "pipeline/match_images.h"

#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace matchloc {
namespace {

const cv::Scalar kInlier(0, 200, 0), kOutlier(0, 0, 230);  // BGR

void draw_match(cv::Mat& canvas, const Match& match, cv::Point2f offset, const cv::Scalar& colour) {
  const cv::Point2f a = match.a, b = match.b + offset;
  cv::line(canvas, a, b, colour, 1, cv::LINE_AA);
  cv::circle(canvas, a, 2, colour, 1, cv::LINE_AA);
  cv::circle(canvas, b, 2, colour, 1, cv::LINE_AA);
}

}  // namespace

cv::Mat draw_pair_matches(const cv::Mat& from_gray, const cv::Mat& to_gray,
                          const std::vector<Match>& matches, const TwoViewResult& measured) {
  if (from_gray.type() != CV_8UC1 || to_gray.type() != CV_8UC1 ||
      from_gray.size() != to_gray.size())
    throw std::invalid_argument("draw_pair_matches: the frames must be 8-bit gray of one size");
  // Stacked along the shorter side, so that the picture stays near square.
  const bool stacked = from_gray.cols >= from_gray.rows;
  const cv::Point2f offset = stacked ? cv::Point2f(0, static_cast<float>(from_gray.rows))
                                     : cv::Point2f(static_cast<float>(from_gray.cols), 0);
  cv::Mat canvas(stacked ? from_gray.rows * 2 : from_gray.rows,
                 stacked ? from_gray.cols : from_gray.cols * 2, CV_8UC3);
  // Into the two halves of the canvas directly: cvtColor keeps a destination of the right size.
  cv::Mat from_half = canvas(cv::Rect(cv::Point(), from_gray.size()));
  cv::Mat to_half = canvas(cv::Rect(cv::Point(offset), to_gray.size()));
  cv::cvtColor(from_gray, from_half, cv::COLOR_GRAY2BGR);
  cv::cvtColor(to_gray, to_half, cv::COLOR_GRAY2BGR);

  std::vector<bool> inlier(matches.size(), false);
  if (measured.geometry) {
    for (const int i : measured.geometry->inliers) {
      if (i < 0 || static_cast<std::size_t>(i) >= matches.size())
        throw std::invalid_argument("draw_pair_matches: an inlier index lies outside the matches");
      inlier[static_cast<std::size_t>(i)] = true;
    }
  }
  // The outliers first, so that the inliers stay visible where the two cross.
  for (const bool inliers : {false, true}) {
    for (std::size_t i = 0; i < matches.size(); ++i) {
      if (inlier[i] == inliers)
        draw_match(canvas, matches[i], offset, inliers ? kInlier : kOutlier);
    }
  }
  return canvas;
}

}  // namespace matchloc
