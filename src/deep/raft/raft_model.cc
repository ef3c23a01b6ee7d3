#include "deep/raft/raft_model.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "deep/raft/correlation_lookup.h"

namespace matchloc::deep::raft {
namespace {

constexpr int64_t kHidden = 96;   // hidden_dim of the small model
constexpr int64_t kContext = 64;  // context_dim
constexpr int64_t kFeatures = 128;
constexpr int64_t kMotion = 82;  // the motion encoder's 80 channels and the flow

int padding_to_eight(int size) { return ((size / 8 + 1) * 8 - size) % 8; }

torch::Tensor instance_norm(const torch::Tensor& x) {
  return torch::instance_norm(x, {}, {}, {}, {}, /*use_input_stats=*/true, /*momentum=*/0.1,
                              /*eps=*/1e-5, /*cudnn_enabled=*/false);
}

torch::Tensor norm_relu(const torch::Tensor& x, bool norm) {
  return (norm ? instance_norm(x) : x).relu_();
}

// The model's own normalisation, 2 * (x / 255) - 1, in the original's order of operations.
torch::Tensor normalised(const torch::Tensor& image) { return image.div(255.0).mul(2).sub(1); }

}  // namespace

torch::Tensor coordinate_grid(int64_t h, int64_t w, const torch::Device& device) {
  const auto options = torch::TensorOptions().device(device);
  const std::vector<torch::Tensor> yx =
      torch::meshgrid({torch::arange(h, options), torch::arange(w, options)}, "ij");
  return torch::stack({yx[1], yx[0]}, 0).to(torch::kFloat32).unsqueeze(0);
}

Padding::Padding(cv::Size image) {
  const int width = padding_to_eight(image.width), height = padding_to_eight(image.height);
  left = width / 2;
  right = width - left;
  top = height / 2;
  bottom = height - top;
}

cv::Size Padding::padded(cv::Size image) const {
  return {image.width + left + right, image.height + top + bottom};
}

torch::Tensor image_tensor(const cv::Mat& image, const Padding& padding,
                           const torch::Device& device) {
  CV_Assert(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3));
  cv::Mat padded;
  cv::copyMakeBorder(image, padded, padding.top, padding.bottom, padding.left, padding.right,
                     cv::BORDER_REPLICATE);
  if (padded.channels() == 1) {
    const torch::Tensor gray =
        torch::from_blob(padded.data, {1, 1, padded.rows, padded.cols}, torch::kUInt8);
    return gray.to(device)
        .to(torch::kFloat32)
        .expand({1, 3, padded.rows, padded.cols})
        .contiguous();
  }
  cv::cvtColor(padded, padded, cv::COLOR_BGR2RGB);
  const torch::Tensor rgb =
      torch::from_blob(padded.data, {padded.rows, padded.cols, 3}, torch::kUInt8);
  return rgb.to(device).permute({2, 0, 1}).unsqueeze(0).to(torch::kFloat32).contiguous();
}

CorrelationFeatures CorrelationPyramid::features(const torch::Tensor& fmap) {
  CorrelationFeatures features;
  torch::Tensor level = fmap;
  for (int index = 0; index < kLevels; ++index) {
    if (index > 0) level = torch::avg_pool2d(level, 2, 2);
    features.levels.push_back(level[0].view({level.size(1), -1}).t().contiguous());
    features.heights.push_back(level.size(2));
    features.widths.push_back(level.size(3));
  }
  return features;
}

CorrelationPyramid::CorrelationPyramid(const CorrelationFeatures& a, const CorrelationFeatures& b)
    : queries_(a), keys_(b) {
  if (!a.levels[0].device().is_cpu())
    for (int level = 0; level < kLevels; ++level) volumes_.push_back(volume(level));
}

torch::Tensor CorrelationPyramid::volume(int level) const {
  const auto index = static_cast<std::size_t>(level);
  const torch::Tensor& queries = queries_.levels[0];
  return torch::mm(queries, keys_.levels[index].t())
      .div_(std::sqrt(static_cast<float>(queries.size(1))))
      .view({queries.size(0), 1, keys_.heights[index], keys_.widths[index]});
}

torch::Tensor CorrelationPyramid::lookup(const torch::Tensor& coords) const {
  return coords.device().is_cpu() ? lookup_on_cpu(coords) : lookup_by_grid_sample(coords);
}

torch::Tensor CorrelationPyramid::lookup_by_grid_sample(const torch::Tensor& coords) const {
  const int64_t h = coords.size(2), w = coords.size(3);
  const torch::Tensor centre = coords.permute({0, 2, 3, 1}).reshape({h * w, 1, 1, 2});
  const torch::Tensor d = torch::linspace(-kRadius, kRadius, 2 * kRadius + 1,
                                          torch::TensorOptions().device(coords.device()));
  const std::vector<torch::Tensor> ab = torch::meshgrid({d, d}, "ij");
  const torch::Tensor offsets = torch::stack({ab[0], ab[1]}, -1).unsqueeze(0);  // (d[a], d[b])
  std::vector<torch::Tensor> sampled;
  for (int level = 0; level < kLevels; ++level) {
    const torch::Tensor maps =
        volumes_.empty() ? volume(level) : volumes_[static_cast<std::size_t>(level)];
    const torch::Tensor window = centre / static_cast<double>(1 << level) + offsets;
    // bilinear_sampler of the original: pixel coordinates to grid_sample's [-1, 1].
    const torch::Tensor x = window.select(-1, 0).mul(2).div(maps.size(3) - 1).sub(1);
    const torch::Tensor y = window.select(-1, 1).mul(2).div(maps.size(2) - 1).sub(1);
    sampled.push_back(torch::grid_sampler(maps, torch::stack({x, y}, -1), /*bilinear*/ 0,
                                          /*zeros*/ 0, /*align_corners=*/true)
                          .view({h, w, -1}));
  }
  return torch::cat(sampled, -1).permute({2, 0, 1}).unsqueeze(0).contiguous();
}

torch::Tensor CorrelationPyramid::lookup_on_cpu(const torch::Tensor& coords) const {
  const int64_t h = coords.size(2), w = coords.size(3);
  const torch::Tensor& queries = queries_.levels[0];
  TORCH_CHECK(queries.size(0) == h * w, "raft: coordinates of another grid");
  std::vector<CorrelationLevel> levels;
  for (std::size_t level = 0; level < keys_.levels.size(); ++level)
    levels.push_back(
        {keys_.levels[level].data_ptr<float>(), keys_.heights[level], keys_.widths[level]});
  const torch::Tensor xy = coords.contiguous();
  torch::Tensor out = torch::empty({1, kChannels, h, w}, xy.options());
  lookup_correlation({queries.data_ptr<float>(), h * w, queries.size(1)}, levels, kRadius,
                     xy.data_ptr<float>(), out.data_ptr<float>());
  return out;
}

torch::Tensor Network::Encoder::operator()(const torch::Tensor& normalised) const {
  torch::Tensor x = norm_relu(conv1(normalised), instance_norm);
  for (const Bottleneck& block : blocks) {
    torch::Tensor y = norm_relu(block.conv1(x), instance_norm);
    y = norm_relu(block.conv2(y), instance_norm);
    y = norm_relu(block.conv3(y), instance_norm);
    if (block.downsample.weight.defined()) {
      x = block.downsample(x);
      if (instance_norm) x = raft::instance_norm(x);
    }
    x = (x + y).relu_();
  }
  return conv2(x);
}

Network::Encoder Network::load_encoder(Weights& weights, const std::string& prefix, int64_t out,
                                       bool instance_norm) {
  Encoder encoder;
  encoder.instance_norm = instance_norm;
  encoder.conv1 = load_conv(weights, prefix + ".conv1", {3, 32, 7, 2, 3, true});
  int64_t in = 32;
  const int64_t dims[] = {32, 64, 96}, strides[] = {1, 2, 2};
  for (int layer = 0; layer < 3; ++layer) {
    for (int index = 0; index < 2; ++index) {
      const std::string name =
          prefix + ".layer" + std::to_string(layer + 1) + "." + std::to_string(index);
      const int64_t planes = dims[layer], stride = index == 0 ? strides[layer] : 1;
      Bottleneck block;
      block.conv1 = load_conv(weights, name + ".conv1", {in, planes / 4, 1, 1, 0, true});
      block.conv2 =
          load_conv(weights, name + ".conv2", {planes / 4, planes / 4, 3, stride, 1, true});
      block.conv3 = load_conv(weights, name + ".conv3", {planes / 4, planes, 1, 1, 0, true});
      if (stride != 1)
        block.downsample =
            load_conv(weights, name + ".downsample.0", {in, planes, 1, stride, 0, true});
      encoder.blocks.push_back(block);
      in = planes;
    }
  }
  encoder.conv2 = load_conv(weights, prefix + ".conv2", {96, out, 1, 1, 0, true});
  return encoder;
}

Network::Network(const std::string& weights_path, const torch::Device& device) : device_(device) {
  Weights weights(weights_path);
  fnet_ = load_encoder(weights, "fnet", kFeatures, /*instance_norm=*/true);
  cnet_ = load_encoder(weights, "cnet", kHidden + kContext, /*instance_norm=*/false);

  const std::string motion = "update_block.encoder.";
  convc1_ =
      load_conv(weights, motion + "convc1", {CorrelationPyramid::kChannels, 96, 1, 1, 0, true});
  convf1_ = load_conv(weights, motion + "convf1", {2, 64, 7, 1, 3, true});
  convf2_ = load_conv(weights, motion + "convf2", {64, 32, 3, 1, 1, true});
  motion_conv_ = load_conv(weights, motion + "conv", {128, kMotion - 2, 3, 1, 1, true});

  // The GRU's input is cat[h, relu(context), motion]: the context part of each convolution is
  // the same in every iteration, so it is applied once per frame (context_gates_).
  const int64_t gru_in = kHidden + kContext + kMotion;
  std::vector<torch::Tensor> hidden_motion, context, biases;
  for (const char* gate : {"convz", "convr", "convq"}) {
    const Conv2d conv = load_conv(weights, std::string("update_block.gru.") + gate,
                                  {gru_in, kHidden, 3, 1, 1, true});
    hidden_motion.push_back(torch::cat(
        {conv.weight.slice(1, 0, kHidden), conv.weight.slice(1, kHidden + kContext)}, 1));
    context.push_back(conv.weight.slice(1, kHidden, kHidden + kContext));
    biases.push_back(conv.bias);
  }
  gates_zr_ = {torch::cat({hidden_motion[0], hidden_motion[1]}, 0), {}, 1, 1};
  gate_q_ = {hidden_motion[2], {}, 1, 1};
  context_gates_ = {torch::cat(context, 0).contiguous(), torch::cat(biases, 0), 1, 1};

  head1_ = load_conv(weights, "update_block.flow_head.conv1", {kHidden, 128, 3, 1, 1, true});
  head2_ = load_conv(weights, "update_block.flow_head.conv2", {128, 2, 3, 1, 1, true});
  weights.expect_all_taken();

  for (Encoder* encoder : {&fnet_, &cnet_}) {
    to_device(encoder->conv1, device);
    to_device(encoder->conv2, device);
    for (Bottleneck& block : encoder->blocks)
      for (Conv2d* conv : {&block.conv1, &block.conv2, &block.conv3, &block.downsample})
        to_device(*conv, device);
  }
  for (Conv2d* conv : {&convc1_, &convf1_, &convf2_, &motion_conv_, &gates_zr_, &gate_q_,
                       &context_gates_, &head1_, &head2_})
    to_device(*conv, device);
}

torch::Tensor Network::features(const torch::Tensor& image) const {
  return fnet_(normalised(image));
}

torch::Tensor Network::context(const torch::Tensor& image) const {
  return cnet_(normalised(image));
}

Encoding Network::encode(const torch::Tensor& image, bool with_context) const {
  const torch::Tensor input = normalised(image);
  Encoding encoding;
  encoding.correlation = CorrelationPyramid::features(fnet_(input));
  if (with_context) {
    const torch::Tensor context = cnet_(input);
    encoding.hidden = context.slice(1, 0, kHidden).tanh();
    encoding.context_gates = context_gates_(context.slice(1, kHidden).relu());
  }
  return encoding;
}

torch::Tensor Network::flow(const Encoding& a, const CorrelationPyramid& correlation,
                            int iterations, std::vector<torch::Tensor>* each) const {
  const torch::Tensor coords0 =
      coordinate_grid(a.correlation.heights[0], a.correlation.widths[0], device_);
  const torch::Tensor context_zr = a.context_gates.slice(1, 0, 2 * kHidden);
  const torch::Tensor context_q = a.context_gates.slice(1, 2 * kHidden);
  torch::Tensor coords1 = coords0, hidden = a.hidden;
  for (int iteration = 0; iteration < iterations; ++iteration) {
    const torch::Tensor corr = correlation.lookup(coords1);
    const torch::Tensor flow = coords1 - coords0;
    // SmallMotionEncoder
    const torch::Tensor cor = convc1_(corr).relu_();
    const torch::Tensor flo = convf2_(convf1_(flow).relu_()).relu_();
    const torch::Tensor motion =
        torch::cat({motion_conv_(torch::cat({cor, flo}, 1)).relu_(), flow}, 1);
    // ConvGRU
    const torch::Tensor zr = gates_zr_(torch::cat({hidden, motion}, 1)).add_(context_zr).sigmoid_();
    const torch::Tensor z = zr.slice(1, 0, kHidden), r = zr.slice(1, kHidden);
    const torch::Tensor q = gate_q_(torch::cat({r * hidden, motion}, 1)).add_(context_q).tanh_();
    hidden = (1 - z) * hidden + z * q;
    // FlowHead
    coords1 = coords1 + head2_(head1_(hidden).relu_());
    if (each != nullptr) each->push_back(coords1 - coords0);
  }
  return coords1 - coords0;
}

torch::Tensor upflow8(const torch::Tensor& flow) {
  return torch::upsample_bilinear2d(flow, {8 * flow.size(2), 8 * flow.size(3)},
                                    /*align_corners=*/true)
      .mul(8);
}

}  // namespace matchloc::deep::raft
