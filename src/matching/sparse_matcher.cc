#include "matching/sparse_matcher.h"

#include "matching/image_checks.h"
#include "matching/keypoint_selection.h"

namespace matchloc {

std::vector<cv::Point2f> KeypointFeatures::locations() const {
  std::vector<cv::Point2f> points;
  cv::KeyPoint::convert(keypoints, points);
  return points;
}

SparseMatcher::SparseMatcher(std::string name, Detection detection,
                             DescriptorMatchOptions match_options)
    : name_(std::move(name)), detection_(std::move(detection)), match_options_(match_options) {}

std::shared_ptr<const FrameFeatures> SparseMatcher::prepare(const cv::Mat& gray,
                                                            const cv::Mat& mask) const {
  check_image_and_mask(name_, gray, mask);
  auto features = std::make_shared<KeypointFeatures>();
  cv::Feature2D& detector = *detection_.detector;
  if (detection_.spread_count > 0) {
    detector.detect(gray, features->keypoints, mask);
    features->keypoints =
        spread_keypoints(features->keypoints, detection_.spread_count, detection_.spread_cell_px);
    detector.compute(gray, features->keypoints, features->descriptors);
  } else {
    detector.detectAndCompute(gray, mask, features->keypoints, features->descriptors);
  }
  return features;
}

std::vector<Match> SparseMatcher::match(const FrameFeatures& a, const FrameFeatures& b) const {
  const auto& fa = features_of<KeypointFeatures>(name_, a);
  const auto& fb = features_of<KeypointFeatures>(name_, b);
  std::vector<Match> matches;
  for (const DescriptorMatch& m : match_descriptors(fa.descriptors, fb.descriptors, match_options_))
    matches.push_back({fa.keypoints[m.a].pt, fb.keypoints[m.b].pt, m.confidence, m.a, m.b});
  return matches;
}

}  // namespace matchloc
