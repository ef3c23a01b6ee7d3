#include "stage2/augment/pair_sample.h"

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace matchloc::stage2 {
namespace {

void require(const cv::Mat& mat, const char* field, int type, const cv::Size& size,
             const std::string& where) {
  if (mat.empty()) throw InputError(where, std::string(field) + " is empty");
  if (mat.type() != type)
    throw InputError(where, std::string(field) + " has type " + cv::typeToString(mat.type()) +
                                ", expected " + cv::typeToString(type));
  if (mat.size() != size)
    throw InputError(where, std::string(field) + " is " + std::to_string(mat.cols) + "x" +
                                std::to_string(mat.rows) + ", the camera " +
                                std::to_string(size.width) + "x" + std::to_string(size.height));
}

}  // namespace

void validate(const PairSample& sample, const std::string& where) {
  sample.camera.validate(where);
  const cv::Size size(sample.camera.width, sample.camera.height);
  if (size.width <= 0 || size.height <= 0) throw InputError(where, "camera size is unknown");
  const int image_type = sample.image_a.type();
  if (image_type != CV_8UC1 && image_type != CV_8UC3)
    throw InputError(where,
                     "image_a must be CV_8UC1 or CV_8UC3, not " + cv::typeToString(image_type));
  require(sample.image_a, "image_a", image_type, size, where);
  require(sample.image_b, "image_b", image_type, size, where);
  require(sample.depth_a, "depth_a", CV_32F, size, where);
  require(sample.depth_b, "depth_b", CV_32F, size, where);
  require(sample.flow, "flow", CV_32FC2, size, where);
  if (!sample.target.all_finite()) throw InputError(where, "target pose is not finite");
  if (!sample.stage1.all_finite()) throw InputError(where, "stage-1 pose is not finite");
}

namespace {

cv::Mat resize_nearest(const cv::Mat& m, cv::Size size) {
  cv::Mat out;
  cv::resize(m, out, size, 0, 0, cv::INTER_NEAREST);
  return out;
}

}  // namespace

PairSample resize_sample(const PairSample& sample, const cv::Size& size) {
  const cv::Size from = sample.image_a.size();
  if (from == size) return sample;
  const double sx = static_cast<double>(size.width) / from.width;
  const double sy = static_cast<double>(size.height) / from.height;
  PairSample out = sample;
  const int shrink = size.area() < from.area() ? cv::INTER_AREA : cv::INTER_LINEAR;
  cv::resize(sample.image_a, out.image_a, size, 0, 0, shrink);
  cv::resize(sample.image_b, out.image_b, size, 0, 0, shrink);
  out.depth_a = resize_nearest(sample.depth_a, size);
  out.depth_b = resize_nearest(sample.depth_b, size);
  out.flow = resize_nearest(sample.flow, size);
  out.flow.forEach<cv::Vec2f>([&](cv::Vec2f& f, const int*) {
    f[0] = static_cast<float>(f[0] * sx);
    f[1] = static_cast<float>(f[1] * sy);
  });
  // Pixel centres: u' + 0.5 = s (u + 0.5).
  out.camera.fx = sample.camera.fx * sx;
  out.camera.fy = sample.camera.fy * sy;
  out.camera.cx = (sample.camera.cx + 0.5) * sx - 0.5;
  out.camera.cy = (sample.camera.cy + 0.5) * sy - 0.5;
  out.camera.width = size.width;
  out.camera.height = size.height;
  return out;
}

}  // namespace matchloc::stage2
