// The optical-flow interface: dense motion from one image to the next, for dense matching and
// for the refinement network's flow input. Implementations: "raft" (deep/, LibTorch).
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace matchloc {

class FlowEstimator {
 public:
  virtual ~FlowEstimator() = default;
  virtual std::string name() const = 0;
  // a, b: images of the same size, 8-bit gray (replicated to the channels a model needs) or
  // 8-bit BGR. Returns CV_32FC2 of that size: the pixel (x, y) of a is seen at
  // (x, y) + flow(y, x) in b. Throws std::invalid_argument for other image types or sizes.
  virtual cv::Mat estimate(const cv::Mat& a, const cv::Mat& b) const = 0;
};

}  // namespace matchloc
