#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace matchloc::io {

// Decodes an image as 8-bit grayscale. Throws InputError naming the file when it is missing,
// empty, corrupt or not an image.
cv::Mat load_gray(const std::string& path);

// Encodes `image` in the format the file's extension names (.png, .jpg, ...). Throws InputError
// naming the file when it cannot be written.
void write_image(const std::string& path, const cv::Mat& image);

}  // namespace matchloc::io
