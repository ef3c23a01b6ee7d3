#include "deep/midas/midas_net.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace matchloc::deep::midas {
namespace {

constexpr double kBatchNormEps = 1e-3;  // geffnet's TF-ported BatchNorms, not PyTorch's 1e-5
constexpr int kSide = 256;              // Resize(256, 256) of midas_v21_small_256
constexpr int kMultiple = 32;           // the encoder's output stride
constexpr int64_t kExpansion = 6;       // InvertedResidual's mid = 6 x in
constexpr double kMean[3] = {0.485, 0.456, 0.406};  // ImageNet, RGB
constexpr double kStd[3] = {0.229, 0.224, 0.225};

// ReLU6 of EfficientNet-Lite, in place on a fresh convolution output.
torch::Tensor relu6_(torch::Tensor x) { return x.clamp_(0, 6); }

// TF "SAME" padding of Conv2dSameExport: zeros, the odd pixel after (bottom/right); only the
// stride-2 convolutions are loaded without padding and need it.
torch::Tensor same_padded(const Conv2d& conv, const torch::Tensor& x) {
  if (conv.stride == 1) return conv(x);
  const int64_t kernel = conv.weight.size(2);
  const auto total = [&](int64_t size) {
    const int64_t out = (size + conv.stride - 1) / conv.stride;
    return std::max<int64_t>((out - 1) * conv.stride + kernel - size, 0);
  };
  const int64_t rows = total(x.size(2)), cols = total(x.size(3));
  return conv(torch::constant_pad_nd(x, {cols / 2, cols - cols / 2, rows / 2, rows - rows / 2}));
}

torch::Tensor upsample2(const torch::Tensor& x, bool align_corners) {
  return torch::upsample_bilinear2d(x, {2 * x.size(2), 2 * x.size(3)}, align_corners);
}

// A bias-free convolution of the encoder with the BatchNorm after it folded in. Stride-2 ones
// get no padding here: same_padded adds TF's asymmetric padding.
Conv2d conv_bn(Weights& weights, const std::string& conv, const std::string& norm, int64_t in,
               int64_t out, int64_t kernel, int64_t stride, int64_t groups = 1) {
  const int64_t padding = stride == 1 ? (kernel - 1) / 2 : 0;
  return fold_batch_norm(
      load_conv(weights, conv, {in, out, kernel, stride, padding, false, groups}), weights, norm,
      kBatchNormEps);
}

// One stage of EfficientNet: `repeats` blocks, the first from `in` with `stride`.
struct StageShape {
  const char* prefix;
  int64_t in, out, kernel, stride, repeats;
};

// Which of pretrained.layer1..4 each stage belongs to (layer1 also has the stem and the DS block).
struct LayerStages {
  int layer;
  StageShape stage;
};

const LayerStages kStages[] = {
    {0, {"pretrained.layer1.4", 24, 32, 3, 2, 3}},
    {1, {"pretrained.layer2.0", 32, 48, 5, 2, 3}},
    {2, {"pretrained.layer3.0", 48, 96, 3, 2, 5}},
    {2, {"pretrained.layer3.1", 96, 136, 5, 1, 5}},
    {3, {"pretrained.layer4.0", 136, 232, 5, 2, 6}},
    {3, {"pretrained.layer4.1", 232, 384, 3, 1, 1}},
};

const int64_t kEncoderChannels[4] = {32, 48, 136, 384};
const int64_t kDecoderChannels[4] = {64, 128, 256, 512};  // features 64, expand: x1, x2, x4, x8

}  // namespace

cv::Size network_size(cv::Size image) {
  const double scale =
      std::min(static_cast<double>(kSide) / image.height, static_cast<double>(kSide) / image.width);
  const auto side = [&](int length) {
    const double scaled = scale * length / kMultiple;
    double rounded = std::nearbyint(scaled) * kMultiple;  // half to even, as np.round
    if (rounded > kSide) rounded = std::floor(scaled) * kMultiple;
    return static_cast<int>(rounded);
  };
  const cv::Size size(side(image.width), side(image.height));
  if (size.width == 0 || size.height == 0)
    throw InputError("midas", "a " + std::to_string(image.width) + "x" +
                                  std::to_string(image.height) +
                                  " image is too elongated for the network (16:1 or more: its "
                                  "shorter side, scaled with the longer to 256, rounds to 0)");
  return size;
}

torch::Tensor input_tensor(const cv::Mat& image, const torch::Device& device) {
  CV_Assert(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3));
  cv::Mat rgb, unit, resized;
  cv::cvtColor(image, rgb, image.channels() == 1 ? cv::COLOR_GRAY2RGB : cv::COLOR_BGR2RGB);
  // In double, as MiDaS's numpy transform: resizing the 8-bit or float32 image differs.
  rgb.convertTo(unit, CV_64F, 1.0 / 255.0);
  const cv::Size size = network_size(image.size());
  cv::resize(unit, resized, size, 0, 0, cv::INTER_CUBIC);

  // Normalised and de-interleaved in one pass, straight into the NCHW tensor.
  torch::Tensor input = torch::empty({1, 3, size.height, size.width}, torch::kFloat32);
  float* planes = input.data_ptr<float>();
  const std::size_t plane = size.area();
  for (int y = 0; y < size.height; ++y) {
    const auto* row = resized.ptr<cv::Vec3d>(y);
    for (int x = 0; x < size.width; ++x)
      for (int c = 0; c < 3; ++c)
        planes[c * plane + static_cast<std::size_t>(y * size.width + x)] =
            static_cast<float>((row[x][c] - kMean[c]) / kStd[c]);
  }
  return input.to(device);
}

torch::Tensor Network::Block::operator()(const torch::Tensor& x) const {
  torch::Tensor y = expand.weight.defined() ? relu6_(expand(x)) : x;
  y = project(relu6_(same_padded(depthwise, y)));
  return residual ? y.add_(x) : y;
}

torch::Tensor Network::ResidualUnit::operator()(const torch::Tensor& x) const {
  // Not in place: the un-rectified x is added.
  return conv2(conv1(x.relu()).relu_()).add_(x);
}

torch::Tensor Network::Fusion::operator()(const torch::Tensor& x,
                                          const torch::Tensor& lateral) const {
  const torch::Tensor fused = lateral.defined() ? unit1(lateral).add_(x) : x;
  return out_conv(upsample2(unit2(fused), /*align_corners=*/true));
}

Network::Block Network::load_block(Weights& weights, const std::string& prefix, int64_t in,
                                   int64_t out, int64_t kernel, int64_t stride) {
  Block block;
  block.residual = stride == 1 && in == out;
  if (prefix == "pretrained.layer1.3.0") {  // the DepthwiseSeparableConv of blocks[0]
    block.depthwise = conv_bn(weights, prefix + ".conv_dw", prefix + ".bn1", in, in, kernel, stride,
                              /*groups=*/in);
    block.project = conv_bn(weights, prefix + ".conv_pw", prefix + ".bn2", in, out, 1, 1);
    return block;
  }
  const int64_t mid = in * kExpansion;
  block.expand = conv_bn(weights, prefix + ".conv_pw", prefix + ".bn1", in, mid, 1, 1);
  block.depthwise = conv_bn(weights, prefix + ".conv_dw", prefix + ".bn2", mid, mid, kernel, stride,
                            /*groups=*/mid);
  block.project = conv_bn(weights, prefix + ".conv_pwl", prefix + ".bn3", mid, out, 1, 1);
  return block;
}

Network::ResidualUnit Network::load_unit(Weights& weights, const std::string& prefix,
                                         int64_t channels) {
  const ConvShape shape{channels, channels, 3, 1, 1, true};
  return {load_conv(weights, prefix + ".conv1", shape),
          load_conv(weights, prefix + ".conv2", shape)};
}

Network::Fusion Network::load_fusion(Weights& weights, const std::string& prefix, int64_t channels,
                                     int64_t out) {
  Fusion fusion;
  // refinenet4's unit1 is in the state dict (and checked, as strict loading would) but never
  // runs: refinenet4 has one input. It is not kept.
  const ResidualUnit unit1 = load_unit(weights, prefix + ".resConfUnit1", channels);
  if (prefix != "scratch.refinenet4") fusion.unit1 = unit1;
  fusion.unit2 = load_unit(weights, prefix + ".resConfUnit2", channels);
  fusion.out_conv = load_conv(weights, prefix + ".out_conv", {channels, out, 1, 1, 0, true});
  return fusion;
}

Network::Network(const std::string& weights_path, const torch::Device& device) : device_(device) {
  Weights weights(weights_path);
  stem_ = conv_bn(weights, "pretrained.layer1.0", "pretrained.layer1.1", 3, 32, 3, 2);
  stages_[0].push_back(load_block(weights, "pretrained.layer1.3.0", 32, 24, 3, 1));
  for (const LayerStages& entry : kStages) {
    const StageShape& s = entry.stage;
    for (int64_t index = 0; index < s.repeats; ++index)
      stages_[entry.layer].push_back(load_block(weights, s.prefix + ("." + std::to_string(index)),
                                                index == 0 ? s.in : s.out, s.out, s.kernel,
                                                index == 0 ? s.stride : 1));
  }
  for (int level = 0; level < 4; ++level) {
    const std::string name = "scratch.layer" + std::to_string(level + 1) + "_rn";
    layer_rn_[level] = load_conv(
        weights, name, {kEncoderChannels[level], kDecoderChannels[level], 3, 1, 1, false});
    const int64_t channels = kDecoderChannels[level];
    refine_[level] = load_fusion(weights, "scratch.refinenet" + std::to_string(level + 1), channels,
                                 level == 0 ? channels : channels / 2);
  }
  head_[0] = load_conv(weights, "scratch.output_conv.0", {64, 32, 3, 1, 1, true});
  head_[1] = load_conv(weights, "scratch.output_conv.2", {32, 32, 3, 1, 1, true});
  head_[2] = load_conv(weights, "scratch.output_conv.4", {32, 1, 1, 1, 0, true});
  weights.expect_all_taken();
  for (Conv2d* conv : convolutions()) to_device(*conv, device);
}

std::vector<Conv2d*> Network::convolutions() {
  std::vector<Conv2d*> all{&stem_};
  for (std::vector<Block>& stage : stages_)
    for (Block& block : stage)
      all.insert(all.end(), {&block.expand, &block.depthwise, &block.project});
  for (int level = 0; level < 4; ++level) {
    Fusion& fusion = refine_[level];
    all.insert(all.end(), {&layer_rn_[level], &fusion.unit1.conv1, &fusion.unit1.conv2,
                           &fusion.unit2.conv1, &fusion.unit2.conv2, &fusion.out_conv});
  }
  for (Conv2d& conv : head_) all.push_back(&conv);
  return all;
}

torch::Tensor Network::forward(const torch::Tensor& input, Trace* trace) const {
  Trace local;
  Trace& t = trace ? *trace : local;
  torch::Tensor x = relu6_(same_padded(stem_, input));
  for (int level = 0; level < 4; ++level) {
    for (const Block& block : stages_[level]) x = block(x);
    t.layer[level] = x;
    t.layer_rn[level] = layer_rn_[level](x);
  }
  t.path[3] = refine_[3](t.layer_rn[3]);
  for (int level = 2; level >= 0; --level)
    t.path[level] = refine_[level](t.path[level + 1], t.layer_rn[level]);
  const torch::Tensor hidden = head_[1](upsample2(head_[0](t.path[0]), /*align_corners=*/false));
  torch::Tensor head = head_[2](hidden.relu_());
  if (trace) {
    trace->head_prerelu = head;
    head = head.relu();
  } else {
    head.relu_();
  }
  return head.squeeze(1);
}

}  // namespace matchloc::deep::midas
