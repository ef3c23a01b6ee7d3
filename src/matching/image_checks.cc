#include "matching/image_checks.h"

namespace matchloc {

void check_image_and_mask(const std::string& matcher, const cv::Mat& gray, const cv::Mat& mask) {
  if (gray.empty() || gray.type() != CV_8UC1)
    throw std::invalid_argument(matcher + ": the image must be a non-empty 8-bit gray image");
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != gray.size()))
    throw std::invalid_argument(matcher + ": the mask must be empty or 8-bit of the image's size");
}

}  // namespace matchloc
