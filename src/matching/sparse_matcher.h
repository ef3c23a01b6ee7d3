// Sparse matchers: keypoints and descriptors of an OpenCV detector, matched with the ratio
// test and the mutual check.
#pragma once

#include <opencv2/features2d.hpp>

#include "matching/descriptor_matching.h"
#include "matching/matcher.h"

namespace matchloc {

struct KeypointFeatures final : FrameFeatures {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // one row per keypoint
  std::vector<cv::Point2f> locations() const override;
};

// How a frame's keypoints are found: detect and describe in one go, or detect (more than
// needed), keep a spatially even subset, then describe.
struct Detection {
  // Used from const methods only through detect/compute calls that leave its settings alone.
  cv::Ptr<cv::Feature2D> detector;
  int spread_count = 0;    // > 0: keep this many keypoints spread over the image
  int spread_cell_px = 0;  // the cell size of the spreading
};

class SparseMatcher final : public Matcher {
 public:
  SparseMatcher(std::string name, Detection detection, DescriptorMatchOptions match_options);
  std::string name() const override { return name_; }
  std::shared_ptr<const FrameFeatures> prepare(const cv::Mat& gray,
                                               const cv::Mat& mask) const override;
  std::vector<Match> match(const FrameFeatures& a, const FrameFeatures& b) const override;

 private:
  std::string name_;
  Detection detection_;
  DescriptorMatchOptions match_options_;
};

}  // namespace matchloc
