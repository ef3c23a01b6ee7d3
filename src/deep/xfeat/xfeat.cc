#include "deep/xfeat/xfeat.h"

#include <opencv2/imgproc.hpp>
#include <utility>

#include "core/error.h"
#include "deep/keypoint_features.h"
#include "deep/runtime.h"
#include "deep/tensor_image.h"
#include "deep/xfeat/detection.h"
#include "matching/image_checks.h"

namespace matchloc::deep {
namespace {

using xfeat::Backbone;

void validate(const std::string& name, const XFeatOptions& options) {
  if (options.weights.empty()) throw InputError(name, "no weights file given");
  if (options.top_k < 1) throw InputError(name, "top_k must be positive");
  if (!(options.detection_threshold >= 0.f && options.detection_threshold < 1.f))
    throw InputError(name, "the detection threshold must be in [0, 1)");
  if (!(options.min_cosine >= -1.f && options.min_cosine <= 1.f))
    throw InputError(name, "the minimum cosine similarity must be in [-1, 1]");
  check_device(options.device, name);
}

class XFeatMatcher final : public Matcher {
 public:
  // fixed_vga: the backbone takes 640x480 images only (the ONNX export).
  XFeatMatcher(std::string name, std::unique_ptr<const Backbone> backbone, bool fixed_vga,
               const XFeatOptions& options)
      : name_(std::move(name)),
        backbone_(std::move(backbone)),
        fixed_vga_(fixed_vga),
        weights_(options.weights),
        device_(options.device),
        detection_{options.top_k, options.detection_threshold},
        min_cosine_(options.min_cosine) {}

  std::string name() const override { return name_; }
  std::string weights_file() const override { return weights_; }

  std::shared_ptr<const FrameFeatures> prepare(const cv::Mat& gray,
                                               const cv::Mat& mask) const override {
    check_image_and_mask(name_, gray, mask);
    if (fixed_vga_ &&
        (gray.cols != xfeat::OnnxBackbone::kWidth || gray.rows != xfeat::OnnxBackbone::kHeight))
      throw InputError(name_, "the ONNX export is fixed at 640x480, this image is " +
                                  std::to_string(gray.cols) + "x" + std::to_string(gray.rows) +
                                  ": use the matcher 'xfeat' (LibTorch, any size)");
    // Multiples of 32, as the original's preprocess_tensor; the keypoints are scaled back.
    const int width = gray.cols / 32 * 32, height = gray.rows / 32 * 32;
    if (width == 0 || height == 0)
      throw InputError(name_, "the image must be at least 32x32 pixels");

    c10::InferenceMode inference;
    torch::Tensor image = gray_to_tensor(gray, device_);
    cv::Mat allowed = mask;
    if (width != gray.cols || height != gray.rows) {
      image = torch::upsample_bilinear2d(image, {height, width}, /*align_corners=*/false);
      if (!mask.empty()) cv::resize(mask, allowed, {width, height}, 0, 0, cv::INTER_NEAREST);
    }
    const xfeat::Detections found = xfeat::detect_and_compute(backbone_->forward(image), detection_,
                                                              mask_to_tensor(allowed, device_));

    auto features = std::make_shared<LearnedKeypoints>();
    const float scale_x = static_cast<float>(gray.cols) / width;
    const float scale_y = static_cast<float>(gray.rows) / height;
    const torch::Tensor xy = found.keypoints.cpu().contiguous();
    const torch::Tensor scores = found.scores.cpu().contiguous();
    const float* point = xy.data_ptr<float>();
    features->keypoints.reserve(static_cast<std::size_t>(xy.size(0)));
    for (int64_t i = 0; i < xy.size(0); ++i)
      features->keypoints.emplace_back(point[2 * i] * scale_x, point[2 * i + 1] * scale_y);
    features->scores.assign(scores.data_ptr<float>(), scores.data_ptr<float>() + scores.numel());
    features->descriptors = found.descriptors.contiguous();
    return features;
  }

  std::vector<Match> match(const FrameFeatures& a, const FrameFeatures& b) const override {
    c10::InferenceMode inference;
    return match_mutual_nearest(features_of<LearnedKeypoints>(name_, a),
                                features_of<LearnedKeypoints>(name_, b), min_cosine_);
  }

 private:
  std::string name_;
  std::unique_ptr<const Backbone> backbone_;
  bool fixed_vga_;
  std::string weights_;
  torch::Device device_;
  xfeat::DetectionOptions detection_;
  float min_cosine_;
};

}  // namespace

std::unique_ptr<Matcher> make_xfeat_matcher(const XFeatOptions& options) {
  validate("xfeat", options);
  auto backbone =
      std::make_unique<xfeat::TorchBackbone>(options.weights, torch::Device(options.device));
  return std::make_unique<XFeatMatcher>("xfeat", std::move(backbone), false, options);
}

std::unique_ptr<Matcher> make_xfeat_onnx_matcher(const XFeatOptions& options) {
  validate("xfeat-onnx", options);
  if (options.device != "cpu")
    throw InputError("xfeat-onnx",
                     "runs on the CPU (cv::dnn); use the matcher 'xfeat' for " + options.device);
  return std::make_unique<XFeatMatcher>(
      "xfeat-onnx", std::make_unique<xfeat::OnnxBackbone>(options.weights), true, options);
}

}  // namespace matchloc::deep
