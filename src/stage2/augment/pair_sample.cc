#include "stage2/augment/pair_sample.h"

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

}  // namespace matchloc::stage2
