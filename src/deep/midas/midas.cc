#include "deep/midas/midas.h"

#include <torch/torch.h>

#include "core/error.h"
#include "deep/midas/midas_net.h"
#include "deep/runtime.h"

namespace matchloc::deep {

namespace {

std::unique_ptr<midas::Network> load(const std::string& weights, const std::string& device) {
  if (weights.empty()) throw InputError("midas", "no weights file given");
  check_device(device, "midas");
  return std::make_unique<midas::Network>(weights, torch::Device(device));
}

}  // namespace

MidasDepth::MidasDepth(const std::string& weights, const std::string& device)
    : network_(load(weights, device)) {}

MidasDepth::~MidasDepth() = default;
MidasDepth::MidasDepth(MidasDepth&&) noexcept = default;
MidasDepth& MidasDepth::operator=(MidasDepth&&) noexcept = default;

cv::Mat MidasDepth::estimate(const cv::Mat& image) const {
  if (image.empty()) throw InputError("midas", "empty image");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw InputError("midas", "the image must be 8-bit gray or BGR, not OpenCV type " +
                                  cv::typeToString(image.type()));
  c10::InferenceMode inference;
  const torch::Tensor depth = network_->forward(midas::input_tensor(image, network_->device()));
  // run.py's post-processing: bicubic (A = -0.75, align_corners=False) to the image's size.
  const torch::Tensor resized = torch::upsample_bicubic2d(
      depth.unsqueeze(1), {image.rows, image.cols}, /*align_corners=*/false);
  cv::Mat out(image.rows, image.cols, CV_32F);
  torch::from_blob(out.data, {image.rows, image.cols}, torch::kFloat32).copy_(resized[0][0]);
  return out;
}

}  // namespace matchloc::deep
