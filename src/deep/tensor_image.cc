#include "deep/tensor_image.h"

namespace matchloc::deep {
namespace {

torch::Tensor view_bytes(const cv::Mat& image) {
  return torch::from_blob(image.data, {image.rows, image.cols},
                          {static_cast<int64_t>(image.step[0]), 1}, torch::kUInt8);
}

}  // namespace

torch::Tensor gray_to_tensor(const cv::Mat& gray, const torch::Device& device) {
  CV_Assert(gray.type() == CV_8UC1);
  return view_bytes(gray)
      .to(device)
      .to(torch::kFloat32)
      .div_(255.f)
      .view({1, 1, gray.rows, gray.cols});
}

torch::Tensor mask_to_tensor(const cv::Mat& mask, const torch::Device& device) {
  if (mask.empty()) return {};
  CV_Assert(mask.type() == CV_8UC1);
  return view_bytes(mask).to(device).ne(0);
}

cv::Mat tensor_as_mat(const torch::Tensor& plane) {
  CV_Assert(plane.dim() == 2 && plane.scalar_type() == torch::kFloat32 && plane.is_contiguous() &&
            plane.device().is_cpu());
  return cv::Mat(static_cast<int>(plane.size(0)), static_cast<int>(plane.size(1)), CV_32F,
                 plane.data_ptr<float>());
}

}  // namespace matchloc::deep
