// Checks shared by the matchers on what callers hand them.
#pragma once

#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

namespace matchloc {

// Throws std::invalid_argument unless gray is a non-empty CV_8UC1 image and mask is empty or a
// CV_8UC1 image of the same size.
void check_image_and_mask(const std::string& matcher, const cv::Mat& gray, const cv::Mat& mask);

// The features as the matcher's own type; std::invalid_argument when another matcher made them.
template <typename Features, typename Base>
const Features& features_of(const std::string& matcher, const Base& features) {
  if (const auto* own = dynamic_cast<const Features*>(&features)) return *own;
  throw std::invalid_argument(matcher + ": features were prepared by another matcher");
}

}  // namespace matchloc
