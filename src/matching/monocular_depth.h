// The monocular depth interface: relative inverse depth of one image, for the refinement
// network's depth input (depth/'s "midas" source). Implementations: "midas" (deep/, LibTorch).
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace matchloc {

class MonocularDepth {
 public:
  virtual ~MonocularDepth() = default;
  virtual std::string name() const = 0;
  // An 8-bit gray or BGR image; CV_32F of its size, larger = nearer, up to an unknown scale and
  // shift (MiDaS's affine-invariant inverse depth). InputError for images the model cannot take.
  virtual cv::Mat inverse_depth(const cv::Mat& image) const = 0;
};

}  // namespace matchloc
