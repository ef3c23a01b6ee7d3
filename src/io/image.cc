#include "io/image.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <system_error>

#include "core/error.h"

namespace matchloc::io {

cv::Mat load_gray(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw InputError(path, "image file is missing");
  const auto size = std::filesystem::file_size(path, error);
  if (error) throw InputError(path, "cannot read image file: " + error.message());
  // imread would report an empty file as undecodable; "empty" points at the real cause (an
  // interrupted copy or download).
  if (size == 0) throw InputError(path, "image file is empty");
  cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (gray.empty()) throw InputError(path, "cannot decode image (corrupt or not an image)");
  return gray;
}

void write_image(const std::string& path, const cv::Mat& image) {
  bool written = false;
  try {
    written = cv::imwrite(path, image);
  } catch (const cv::Exception& error) {  // e.g. an extension that names no format
    throw InputError(path, std::string("cannot write the image: ") + error.what());
  }
  if (!written) throw InputError(path, "cannot write the image");
}

}  // namespace matchloc::io
