#include "deep/xfeat/backbone.h"

#include <filesystem>
#include <utility>

#include "core/error.h"

namespace matchloc::deep::xfeat {
namespace {

constexpr double kBatchNormEps = 1e-5;  // BatchNorm2d and InstanceNorm2d defaults

struct LayerShape {
  int64_t in, out, kernel = 3, stride = 1;
};

// BasicLayer of the original: conv without bias, BatchNorm2d(affine=False), ReLU; the BatchNorm
// is folded into the conv here.
Conv2d basic_layer(Weights& weights, const std::string& prefix, const LayerShape& shape) {
  const ConvShape conv{shape.in, shape.out, shape.kernel, shape.stride, shape.kernel / 2, false};
  return fold_batch_norm(load_conv(weights, prefix + ".layer.0", conv), weights,
                         prefix + ".layer.1", kBatchNormEps, /*affine=*/false);
}

std::vector<Conv2d> basic_layers(Weights& weights, const std::string& prefix,
                                 const std::vector<LayerShape>& shapes) {
  std::vector<Conv2d> layers;
  for (std::size_t i = 0; i < shapes.size(); ++i)
    layers.push_back(basic_layer(weights, prefix + "." + std::to_string(i), shapes[i]));
  return layers;
}

// A head: BasicLayers 64->64 (1x1), then a plain 1x1 conv with bias to `out` channels.
std::vector<Conv2d> head(Weights& weights, const std::string& prefix, int basic_count,
                         int64_t out) {
  std::vector<Conv2d> layers =
      basic_layers(weights, prefix, std::vector<LayerShape>(basic_count, {64, 64, 1}));
  layers.push_back(
      load_conv(weights, prefix + "." + std::to_string(basic_count), {64, out, 1, 1, 0, true}));
  return layers;
}

// Every layer followed by ReLU, except the last one when it is a head's plain output conv.
torch::Tensor run(const std::vector<Conv2d>& layers, torch::Tensor x, bool last_is_plain) {
  for (std::size_t i = 0; i < layers.size(); ++i) {
    x = layers[i](x);
    if (!(last_is_plain && i + 1 == layers.size())) x.relu_();
  }
  return x;
}

torch::Tensor resized_like(const torch::Tensor& x, const torch::Tensor& like) {
  return torch::upsample_bilinear2d(x, {like.size(2), like.size(3)}, /*align_corners=*/false);
}

void to_device(std::vector<Conv2d>& layers, const torch::Device& device) {
  for (Conv2d& layer : layers) deep::to_device(layer, device);
}

}  // namespace

TorchBackbone::TorchBackbone(const std::string& weights_path, const torch::Device& device) {
  Weights weights(weights_path);
  skip1_ = load_conv(weights, "skip1.1", {1, 24, 1, 1, 0, true});
  block1_ = basic_layers(weights, "block1", {{1, 4}, {4, 8, 3, 2}, {8, 8}, {8, 24, 3, 2}});
  block2_ = basic_layers(weights, "block2", {{24, 24}, {24, 24}});
  block3_ = basic_layers(weights, "block3", {{24, 64, 3, 2}, {64, 64}, {64, 64, 1}});
  block4_ = basic_layers(weights, "block4", {{64, 64, 3, 2}, {64, 64}, {64, 64}});
  block5_ =
      basic_layers(weights, "block5", {{64, 128, 3, 2}, {128, 128}, {128, 128}, {128, 64, 1}});
  fusion_ = basic_layers(weights, "block_fusion", {{64, 64}, {64, 64}});
  fusion_.push_back(load_conv(weights, "block_fusion.2", {64, 64, 1, 1, 0, true}));
  heatmap_head_ = head(weights, "heatmap_head", 2, 1);
  keypoint_head_ = head(weights, "keypoint_head", 3, 65);
  weights.expect_all_taken();

  deep::to_device(skip1_, device);
  for (Block* block : {&block1_, &block2_, &block3_, &block4_, &block5_, &fusion_, &heatmap_head_,
                       &keypoint_head_})
    to_device(*block, device);
}

RawOutputs TorchBackbone::forward(const torch::Tensor& image) const {
  // The original averages the colour channels first; a gray image is its own average.
  const torch::Tensor x = torch::instance_norm(image, {}, {}, {}, {}, /*use_input_stats=*/true,
                                               /*momentum=*/0.1, kBatchNormEps,
                                               /*cudnn_enabled=*/false);
  const torch::Tensor x1 = run(block1_, x, false);
  const torch::Tensor x2 = run(block2_, x1 + skip1_(torch::avg_pool2d(x, 4, 4)), false);
  const torch::Tensor x3 = run(block3_, x2, false);
  const torch::Tensor x4 = run(block4_, x3, false);
  const torch::Tensor x5 = run(block5_, x4, false);
  RawOutputs out;
  out.feats = run(fusion_, x3 + resized_like(x4, x3) + resized_like(x5, x3), true);
  out.heatmap = run(heatmap_head_, out.feats, true).sigmoid_();
  // The original's unfold2d(x, 8): channel ky * 8 + kx holds pixel (8y + ky, 8x + kx).
  out.keypoint_logits = run(keypoint_head_, torch::pixel_unshuffle(x, 8), true);
  return out;
}

namespace {

// A cv::dnn result as a tensor over the same memory, which the tensor keeps alive.
torch::Tensor tensor_over(const cv::Mat& blob) {
  CV_Assert(blob.type() == CV_32F && blob.isContinuous());
  const std::vector<int64_t> sizes(blob.size.p, blob.size.p + blob.dims);
  return torch::from_blob(
      blob.data, sizes, [keep = blob](void*) mutable { keep.release(); }, torch::kFloat32);
}

const std::vector<std::string>& output_names() {
  static const std::vector<std::string> names = {"feats", "keypoints", "heatmap"};
  return names;
}

}  // namespace

OnnxBackbone::OnnxBackbone(const std::string& onnx_path) {
  if (!std::filesystem::is_regular_file(onnx_path))
    throw InputError(onnx_path, "the XFeat ONNX file does not exist");
  try {
    net_ = cv::dnn::readNetFromONNX(onnx_path);
  } catch (const cv::Exception& e) {
    throw InputError(onnx_path, "not a readable ONNX model (" + e.err + ")");
  }
  for (const std::string& name : output_names())
    if (net_.getLayerId(name) < 0)
      throw InputError(onnx_path, "has no output '" + name + "': not the XFeat export");
}

RawOutputs OnnxBackbone::forward(const torch::Tensor& image) const {
  TORCH_CHECK(image.device().is_cpu() && image.dim() == 4 && image.size(0) == 1 &&
                  image.size(1) == 1 && image.size(2) == kHeight && image.size(3) == kWidth,
              "xfeat-onnx: the input must be [1, 1, 480, 640] on the CPU");
  // The export expects three channels and averages them: a replicated gray plane is exact.
  const int sizes[] = {1, 3, kHeight, kWidth};
  cv::Mat input(4, sizes, CV_32F);
  const torch::Tensor gray = image.contiguous();
  torch::from_blob(input.data, {1, 3, kHeight, kWidth}, torch::kFloat32)
      .copy_(gray.expand({1, 3, kHeight, kWidth}));
  std::vector<cv::Mat> blobs;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    net_.setInput(input);
    net_.forward(blobs, output_names());
  }
  return {tensor_over(blobs[0]), tensor_over(blobs[1]), tensor_over(blobs[2])};
}

}  // namespace matchloc::deep::xfeat
