// matching: the Matcher interface, its factory by name and the classical OpenCV matchers
// (sift, orb, akaze: ratio test and mutual check; dis: dense DIS optical flow on a grid).
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace matchloc {

// A correspondence between pixel a in the first image and pixel b in the second (distorted
// pixel coordinates of the images as given), with a confidence in [0, 1].
struct Match {
  cv::Point2f a, b;
  float confidence = 1.f;
};

// What a matcher computes once per frame (keypoints and descriptors, a pyramid, ...), so that a
// frame shared by two consecutive pairs is processed once.
struct FrameFeatures {
  virtual ~FrameFeatures() = default;
};

class Matcher {
 public:
  virtual ~Matcher() = default;
  virtual std::string name() const = 0;
  // gray: 8-bit single-channel image; mask: empty or 8-bit, non-zero where features are allowed.
  virtual std::shared_ptr<const FrameFeatures> prepare(const cv::Mat& gray,
                                                       const cv::Mat& mask) const = 0;
  virtual std::vector<Match> match(const FrameFeatures& a, const FrameFeatures& b) const = 0;
};

struct MatcherOptions {
  int max_features = 8000;     // per image, for the sparse detectors
  float ratio = 0.8f;          // Lowe's ratio test
  bool mutual = true;          // keep only mutual nearest neighbours
  int dense_grid_step = 8;     // dis: sample the flow every N pixels
  float fb_tolerance_px = 1.f; // dis: forward-backward error giving confidence 0.5
};

// "sift", "orb", "akaze", "dis". Throws InputError for an unknown name, listing the known ones.
std::unique_ptr<Matcher> make_matcher(const std::string& name, const MatcherOptions& options = {});
std::vector<std::string> matcher_names();

}  // namespace matchloc
