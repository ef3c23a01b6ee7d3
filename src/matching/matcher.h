// matching: the Matcher interface and the classical OpenCV matchers
// (sift, orb, akaze: ratio test and mutual check; dis: dense DIS optical flow on a grid).
//
// Threads: the matchers use OpenCV's parallel loops, whose thread count the caller fixes once
// (cv::setNumThreads) before matching; sift's descriptor distances come from one GEMM per
// block, which runs on the BLAS library's own threads (OPENBLAS_NUM_THREADS for OpenBLAS).
// Programs that match many frames should call keep_freed_memory_for_reuse() (allocator.h).
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace matchloc {

// A correspondence between pixel a in the first image and pixel b in the second (distorted
// pixel coordinates of the images as given), with a confidence in [0, 1]. index_a / index_b name
// the features it joins: positions in each frame's FrameFeatures::locations() (a sparse
// matcher's keypoints; a dense matcher's sample in the first frame), so that matches of
// consecutive pairs chain into tracks; kNoFeature where the end is no feature of its frame (the
// second end of a dense match, a LoFTR cell corner tracked to sub-pixel).
struct Match {
  static constexpr int kNoFeature = -1;
  cv::Point2f a, b;
  float confidence = 1.f;
  int index_a = kNoFeature, index_b = kNoFeature;
};

// What a matcher computes once per frame (keypoints and descriptors, the image for the flow),
// so that a frame shared by two consecutive pairs is processed once.
struct FrameFeatures {
  virtual ~FrameFeatures() = default;
  // Where features were found (sparse) or flow is sampled (dense), in pixels.
  virtual std::vector<cv::Point2f> locations() const = 0;
};

class Matcher {
 public:
  virtual ~Matcher() = default;
  virtual std::string name() const = 0;
  // gray: 8-bit single-channel image; mask: empty or 8-bit of the same size, non-zero where
  // features are allowed. Throws std::invalid_argument for any other image or mask type.
  virtual std::shared_ptr<const FrameFeatures> prepare(const cv::Mat& gray,
                                                       const cv::Mat& mask) const = 0;
  // a and b must come from this matcher's prepare (std::invalid_argument otherwise).
  virtual std::vector<Match> match(const FrameFeatures& a, const FrameFeatures& b) const = 0;
  // The weights file a learned matcher loaded (recorded with its SHA-256 in a run's
  // config.json); empty for the classical ones.
  virtual std::string weights_file() const { return {}; }
};

}  // namespace matchloc
