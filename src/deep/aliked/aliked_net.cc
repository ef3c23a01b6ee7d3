#include "deep/aliked/aliked_net.h"

#include <map>

#include "core/error.h"

namespace matchloc::deep::aliked {
namespace {

namespace F = torch::nn::functional;
using torch::indexing::Slice;

constexpr int64_t kSamplePoints = 16;  // SDDH M
constexpr int64_t kNmsRadius = 2;
constexpr double kSoftArgmaxTemperature = 0.1;
constexpr double kBatchNormEps = 1e-5;

struct Channels {
  int64_t c1, c2, c3, c4, dim;
};

Channels channels_of(const std::string& variant) {
  static const std::map<std::string, Channels> known = {{"t16", {8, 16, 32, 64, 64}},
                                                        {"n16", {16, 32, 64, 128, 128}}};
  const auto found = known.find(variant);
  if (found == known.end())
    throw InputError("aliked", "unknown variant '" + variant + "' (known: t16, n16)");
  return found->second;
}

// SELU in place on a fresh tensor (the original's gate is nn.SELU(inplace=True)).
torch::Tensor gate(torch::Tensor x) { return torch::selu_(x); }

torch::Tensor moved(const torch::Tensor& tensor, const torch::Device& device) {
  return tensor.defined() ? tensor.to(device) : tensor;
}

// (W - 1, H - 1) of the align_corners frame, as float.
torch::Tensor align_corners_extent(int64_t width, int64_t height, const torch::Device& device) {
  return torch::tensor({static_cast<float>(width - 1), static_cast<float>(height - 1)},
                       torch::TensorOptions().device(device));
}

torch::Tensor max_pool(const torch::Tensor& x) {
  return torch::max_pool2d(x, 2 * kNmsRadius + 1, 1, kNmsRadius);
}

// simple_nms of the original: local maxima of the 5x5 window, then twice: drop the
// neighbourhood of the kept maxima and add the maxima of what is left outside it.
torch::Tensor non_maximum_suppression(const torch::Tensor& scores) {
  const torch::Tensor zeros = torch::zeros_like(scores);
  torch::Tensor is_max = scores == max_pool(scores);
  for (int round = 0; round < 2; ++round) {
    const torch::Tensor suppressed = max_pool(is_max.to(torch::kFloat32)) > 0;
    const torch::Tensor rest = torch::where(suppressed, zeros, scores);
    is_max = is_max | ((rest == max_pool(rest)) & ~suppressed);
  }
  return torch::where(is_max, scores, zeros);
}

// The flat indices (row-major in the H x W map) of the selected NMS peaks.
torch::Tensor select_peaks(const torch::Tensor& nms, const torch::Tensor& scores,
                           const DetectionOptions& options) {
  const torch::Tensor flat = nms.reshape(-1);
  if (options.top_k > 0) return std::get<1>(flat.topk(std::min(options.top_k, flat.numel())));
  torch::Tensor peaks = flat > options.score_threshold;
  // The original falls back to the mean score when no peak passes the threshold.
  if (!peaks.any().item<bool>()) peaks = flat > scores.mean();
  torch::Tensor indices = peaks.nonzero().select(1, 0);
  if (indices.numel() > options.max_keypoints) {
    const torch::Tensor order = std::get<1>(flat.index({indices}).sort(-1, true));
    indices = indices.index({order.index({Slice(0, options.max_keypoints)})});
  }
  return indices;
}

}  // namespace

torch::Tensor deform_conv3x3(const torch::Tensor& x, const torch::Tensor& offset,
                             const torch::Tensor& weight, const torch::Tensor& bias) {
  const int64_t batch = x.size(0), in = x.size(1), h = x.size(2), w = x.size(3);
  const int64_t out = weight.size(0);
  TORCH_CHECK(offset.sizes() == torch::IntArrayRef({batch, 18, h, w}), "deform_conv3x3: offset");
  TORCH_CHECK(weight.sizes() == torch::IntArrayRef({out, in, 3, 3}), "deform_conv3x3: weight");
  const auto options = x.options();
  // Sampling positions of the nine taps: tap k = 3 ky + kx of output pixel (i, j) reads input
  // (i - 1 + ky + dy, j - 1 + kx + dx).
  const torch::Tensor taps = torch::arange(-1, 2, options);
  const torch::Tensor rows = torch::arange(h, options).view({1, 1, h, 1});
  const torch::Tensor cols = torch::arange(w, options).view({1, 1, 1, w});
  const torch::Tensor tap_y = taps.repeat_interleave(3).view({1, 9, 1, 1});
  const torch::Tensor tap_x = taps.repeat({3}).view({1, 9, 1, 1});
  const torch::Tensor yx = offset.view({batch, 9, 2, h, w});
  const torch::Tensor y = yx.select(2, 0) + (rows + tap_y);
  const torch::Tensor x_pos = yx.select(2, 1) + (cols + tap_x);
  // Bilinear sampling as four gathers (one per corner) of every channel at the same flat indices,
  // each corner weighted by its bilinear weight, or zero where it lies outside the map (which
  // makes every sample a pixel or more outside zero, as torchvision's). The samples form the
  // column matrix [B, Cin * 9, h * w] of an im2col, rows in the weight's (cin, ky, kx) order.
  const torch::Tensor y0 = y.floor(), x0 = x_pos.floor();
  const torch::Tensor fy = y - y0, fx = x_pos - x0;
  const torch::Tensor map = x.reshape({batch, in, h * w});
  torch::Tensor columns = torch::zeros({batch, in, 9 * h * w}, options);
  for (int dy = 0; dy < 2; ++dy) {
    const torch::Tensor yy = y0 + dy;
    const torch::Tensor row_weight = (dy ? fy : 1 - fy) * ((yy >= 0) & (yy <= h - 1));
    const torch::Tensor row_start = yy.clamp(0, h - 1) * w;
    for (int dx = 0; dx < 2; ++dx) {
      const torch::Tensor xx = x0 + dx;
      const torch::Tensor weight_of_corner =
          (row_weight * (dx ? fx : 1 - fx) * ((xx >= 0) & (xx <= w - 1))).view({batch, 1, -1});
      const torch::Tensor index =
          (row_start + xx.clamp(0, w - 1)).to(torch::kLong).view({batch, 1, -1});
      columns.addcmul_(map.gather(2, index.expand({batch, in, 9 * h * w})), weight_of_corner);
    }
  }
  columns = columns.view({batch, in * 9, h * w});
  torch::Tensor result = torch::matmul(weight.reshape({out, in * 9}), columns);
  if (bias.defined()) result.add_(bias.view({1, out, 1}));
  return result.view({batch, out, h, w});
}

torch::Tensor AlikedNet::EncoderConv::operator()(const torch::Tensor& x) const {
  if (!offset.weight.defined()) return conv(x);
  const double limit = std::max(x.size(2), x.size(3)) / 4.0;
  return deform_conv3x3(x, offset(x).clamp_(-limit, limit), conv.weight, conv.bias);
}

torch::Tensor AlikedNet::ResBlock::operator()(const torch::Tensor& x) const {
  torch::Tensor out = conv2(gate(conv1(x)));
  return gate(out.add_(downsample(x)));
}

AlikedNet::EncoderConv AlikedNet::load_encoder_conv(Weights& weights, const std::string& block,
                                                    int index, int64_t in, int64_t out,
                                                    bool deformable) const {
  const std::string name = block + ".conv" + std::to_string(index);
  EncoderConv layer;
  if (deformable) {
    layer.offset = load_conv(weights, name + ".offset_conv", {in, 18, 3, 1, 1, true});
    layer.conv = load_conv(weights, name + ".regular_conv", {in, out, 3, 1, 1, false});
  } else {
    layer.conv = load_conv(weights, name, {in, out, 3, 1, 1, false});
  }
  layer.conv =
      fold_batch_norm(layer.conv, weights, block + ".bn" + std::to_string(index), kBatchNormEps);
  return layer;
}

AlikedNet::ResBlock AlikedNet::load_res_block(Weights& weights, const std::string& block,
                                              int64_t in, int64_t out, bool deformable) const {
  ResBlock result;
  result.conv1 = load_encoder_conv(weights, block, 1, in, out, deformable);
  result.conv2 = load_encoder_conv(weights, block, 2, out, out, deformable);
  result.downsample = load_conv(weights, block + ".downsample", {in, out, 1, 1, 0, true});
  return result;
}

AlikedNet::AlikedNet(const std::string& weights_path, const std::string& variant,
                     const torch::Device& device) {
  const Channels c = channels_of(variant);
  dim_ = c.dim;
  Weights weights(weights_path);
  block1_conv1_ = fold_batch_norm(load_conv(weights, "block1.conv1", {3, c.c1, 3, 1, 1, false}),
                                  weights, "block1.bn1", kBatchNormEps);
  // A gray image is RGB with three equal channels: the three input channels' kernels summed.
  block1_conv1_gray_ = block1_conv1_;
  block1_conv1_gray_.weight = block1_conv1_.weight.sum(1, true);
  block1_conv2_ = fold_batch_norm(load_conv(weights, "block1.conv2", {c.c1, c.c1, 3, 1, 1, false}),
                                  weights, "block1.bn2", kBatchNormEps);
  block2_ = load_res_block(weights, "block2", c.c1, c.c2, false);
  block3_ = load_res_block(weights, "block3", c.c2, c.c3, true);
  block4_ = load_res_block(weights, "block4", c.c3, c.c4, true);
  const int64_t level_channels[4] = {c.c1, c.c2, c.c3, c.c4};
  for (int level = 0; level < 4; ++level)
    reduce_[level] = load_conv(weights, "conv" + std::to_string(level + 1),
                               {level_channels[level], dim_ / 4, 1, 1, 0, false});
  const Conv2d first_score = load_conv(weights, "score_head.0", {dim_, 8, 1, 1, 0, false});
  for (int level = 0; level < 4; ++level)
    score_first_[level].weight = first_score.weight.narrow(1, level * dim_ / 4, dim_ / 4).clone();
  const ConvShape head[3] = {
      {8, 4, 3, 1, 1, false}, {4, 4, 3, 1, 1, false}, {4, 1, 3, 1, 1, false}};
  for (int layer = 0; layer < 3; ++layer)
    score_head_[layer] =
        load_conv(weights, "score_head." + std::to_string(2 * layer + 2), head[layer]);
  const Conv2d patch_offsets =
      load_conv(weights, "desc_head.offset_conv.0", {dim_, 2 * kSamplePoints, 3, 1, 0, true});
  desc_offset_[0] = {patch_offsets.weight.permute({0, 2, 3, 1}).reshape({2 * kSamplePoints, -1}),
                     patch_offsets.bias};
  const Conv2d mixing = load_conv(weights, "desc_head.offset_conv.2",
                                  {2 * kSamplePoints, 2 * kSamplePoints, 1, 1, 0, true});
  desc_offset_[1] = {mixing.weight.view({2 * kSamplePoints, 2 * kSamplePoints}), mixing.bias};
  desc_sample_weight_ =
      weights.take("desc_head.sf_conv.weight", {dim_, dim_, 1, 1}).view({dim_, dim_});
  desc_aggregation_ = weights.take("desc_head.agg_weights", {kSamplePoints, dim_, dim_})
                          .view({kSamplePoints * dim_, dim_});
  weights.expect_all_taken();
  to(device);
}

void AlikedNet::to(const torch::Device& device) {
  for (Conv2d* conv : {&block1_conv1_, &block1_conv1_gray_, &block1_conv2_})
    to_device(*conv, device);
  for (ResBlock* block : {&block2_, &block3_, &block4_}) {
    for (EncoderConv* layer : {&block->conv1, &block->conv2}) {
      to_device(layer->conv, device);
      to_device(layer->offset, device);
    }
    to_device(block->downsample, device);
  }
  for (Conv2d& conv : reduce_) to_device(conv, device);
  for (Conv2d& conv : score_first_) to_device(conv, device);
  for (Conv2d& conv : score_head_) to_device(conv, device);
  for (Linear& linear : desc_offset_) to_device(linear, device);
  desc_sample_weight_ = moved(desc_sample_weight_, device);
  desc_aggregation_ = moved(desc_aggregation_, device);
}

DenseMaps AlikedNet::dense_maps(const torch::Tensor& image) const {
  const int64_t height = image.size(2), width = image.size(3);
  // Replicate-padded to a multiple of 32, split as the original's InputPadder.
  const int64_t pad_h = (32 - height % 32) % 32, pad_w = (32 - width % 32) % 32;
  const int64_t top = pad_h / 2, left = pad_w / 2;
  const torch::Tensor padded =
      pad_h || pad_w ? torch::replication_pad2d(image, {left, pad_w - left, top, pad_h - top})
                     : image;
  const Conv2d& first = image.size(1) == 1 ? block1_conv1_gray_ : block1_conv1_;
  const torch::Tensor x1 = gate(block1_conv2_(gate(first(padded))));
  const torch::Tensor x2 = block2_(torch::avg_pool2d(x1, 2, 2));
  const torch::Tensor x3 = block3_(torch::avg_pool2d(x2, 4, 4));
  const torch::Tensor x4 = block4_(torch::avg_pool2d(x3, 4, 4));

  const std::vector<int64_t> full = {x1.size(2), x1.size(3)};
  const torch::Tensor* encoded[4] = {&x1, &x2, &x3, &x4};
  DenseMaps maps;
  torch::Tensor score;
  for (int level = 0; level < 4; ++level) {
    const torch::Tensor reduced = gate(reduce_[level](*encoded[level]));
    const torch::Tensor part = score_first_[level](reduced);
    if (level == 0)
      score = part;
    else
      score.add_(torch::upsample_bilinear2d(part, full, true));
    maps.features.levels[level] = reduced[0].permute({1, 2, 0}).contiguous();
  }
  for (const Conv2d& layer : score_head_) score = layer(gate(score));
  maps.scores = score.sigmoid_()
                    .index({Slice(), Slice(), Slice(top, top + height), Slice(left, left + width)})
                    .contiguous();
  maps.features.top = top;
  maps.features.left = left;
  maps.features.height = height;
  maps.features.width = width;
  return maps;
}

torch::Tensor features_at(const FeaturePyramid& features, const torch::Tensor& x,
                          const torch::Tensor& y) {
  const torch::Tensor& full = features.levels[0];
  const int64_t full_height = full.size(0), full_width = full.size(1), channels = full.size(2);
  const torch::Tensor row = y + features.top, col = x + features.left;
  std::vector<torch::Tensor> parts = {
      full.view({-1, channels}).index_select(0, row * full_width + col)};
  // upsample_bilinear2d with align_corners: source = destination (in - 1) / (out - 1), in float.
  const auto source = [](const torch::Tensor& destination, int64_t in, int64_t out) {
    const float scale = out > 1 ? static_cast<float>(in - 1) / static_cast<float>(out - 1) : 0.f;
    const torch::Tensor position = destination.to(torch::kFloat32) * scale;
    const torch::Tensor low = position.to(torch::kLong);
    const torch::Tensor high = (low + 1).clamp_max(in - 1);
    return std::tuple{low, high, (position - low).clamp_(0, 1).unsqueeze(1)};
  };
  for (int level = 1; level < 4; ++level) {
    const torch::Tensor& map = features.levels[level];
    const int64_t h = map.size(0), w = map.size(1);
    const torch::Tensor rows = map.view({-1, channels});
    const auto [y0, y1, fy] = source(row, h, full_height);
    const auto [x0, x1, fx] = source(col, w, full_width);
    const auto at = [&](const torch::Tensor& yy, const torch::Tensor& xx) {
      return rows.index_select(0, yy * w + xx);
    };
    parts.push_back((1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x1)) +
                    fy * ((1 - fx) * at(y1, x0) + fx * at(y1, x1)));
  }
  return F::normalize(torch::cat(parts, 1), F::NormalizeFuncOptions().p(2).dim(1));
}

Keypoints detect_keypoints(const torch::Tensor& scores, const DetectionOptions& options,
                           const torch::Tensor& allowed) {
  const int64_t height = scores.size(2), width = scores.size(3);
  const torch::Device device = scores.device();
  torch::Tensor nms = non_maximum_suppression(scores);
  const int64_t r = kNmsRadius;
  nms.index_put_({Slice(), Slice(), Slice(0, r)}, 0);
  nms.index_put_({Slice(), Slice(), Slice(height - r, torch::indexing::None)}, 0);
  nms.index_put_({Slice(), Slice(), Slice(), Slice(0, r)}, 0);
  nms.index_put_({Slice(), Slice(), Slice(), Slice(width - r, torch::indexing::None)}, 0);
  if (allowed.defined()) nms.mul_(allowed);
  const torch::Tensor peaks = select_peaks(nms, scores, options);

  // Soft-argmax over the 5x5 window of the score map (zero outside), as the original's unfold.
  const int64_t side = 2 * r + 1, padded_width = width + 2 * r;
  const torch::Tensor padded =
      F::pad(scores.view({height, width}), F::PadFuncOptions({r, r, r, r}));
  const torch::Tensor window =
      torch::arange(side, torch::TensorOptions().dtype(torch::kLong).device(device));
  const torch::Tensor window_offsets =
      (window.view({side, 1}) * padded_width + window.view({1, side})).view({1, side * side});
  const torch::Tensor peak_x = peaks.remainder(width), peak_y = peaks.div(width, "trunc");
  const torch::Tensor patch =
      padded.reshape(-1).index({(peak_y * padded_width + peak_x).view({-1, 1}) + window_offsets});
  const torch::Tensor weights =
      ((patch - std::get<0>(patch.max(1, true))) / kSoftArgmaxTemperature).exp_();
  const torch::Tensor steps = torch::linspace(-r, r, side, scores.options());
  const torch::Tensor grid =  // (dx, dy) of window entry 5 (dy + 2) + (dx + 2)
      torch::stack({steps.repeat({side}), steps.repeat_interleave(side)}, 1);
  const torch::Tensor residual = weights.mm(grid) / weights.sum(1, true);
  const torch::Tensor extent = align_corners_extent(width, height, device);
  torch::Tensor normalised =
      (torch::stack({peak_x, peak_y}, 1).to(torch::kFloat32) + residual) / extent * 2 - 1;
  if (allowed.defined() && normalised.size(0) > 0) {
    const torch::Tensor pixel = to_pixels(normalised, width, height).round().to(torch::kLong);
    const torch::Tensor inside = allowed.index(
        {pixel.select(1, 1).clamp(0, height - 1), pixel.select(1, 0).clamp(0, width - 1)});
    normalised = normalised.index({inside});
  }
  const torch::Tensor sampled = F::grid_sample(scores, normalised.reshape({1, 1, -1, 2}),
                                               F::GridSampleFuncOptions()
                                                   .mode(torch::kBilinear)
                                                   .padding_mode(torch::kZeros)
                                                   .align_corners(true));
  return {normalised, sampled.view({-1})};
}

torch::Tensor to_pixels(const torch::Tensor& normalised, int64_t width, int64_t height) {
  return align_corners_extent(width, height, normalised.device()) * (normalised + 1) / 2;
}

Descriptors AlikedNet::describe(const FeaturePyramid& features,
                                const torch::Tensor& keypoints) const {
  // Blocks of keypoints keep the sampled features (73 pixels of D channels per keypoint) small.
  constexpr int64_t kBlock = 512;
  std::vector<torch::Tensor> descriptors, offsets;
  for (int64_t begin = 0; begin < keypoints.size(0); begin += kBlock) {
    const Descriptors block = describe_block(
        features, keypoints.narrow(0, begin, std::min(kBlock, keypoints.size(0) - begin)));
    descriptors.push_back(block.descriptors);
    offsets.push_back(block.offsets);
  }
  if (descriptors.empty())
    return {torch::zeros({0, dim_}, keypoints.options()),
            torch::zeros({0, kSamplePoints, 2}, keypoints.options())};
  return {torch::cat(descriptors), torch::cat(offsets)};
}

Descriptors AlikedNet::describe_block(const FeaturePyramid& features,
                                      const torch::Tensor& keypoints) const {
  const int64_t height = features.height, width = features.width, n = keypoints.size(0);
  const torch::Tensor extent = align_corners_extent(width, height, keypoints.device());
  const torch::Tensor position = (keypoints / 2 + 0.5) * extent;  // [N, 2] pixels (x, y)
  const torch::Tensor pixel = position.to(torch::kLong);

  // The 3x3 patch at the truncated position, its corner clamped into the map as the original's
  // pure-PyTorch get_patches does (no zero padding); rows of [N, 9 D] in (ky, kx, d) order.
  const torch::Tensor steps = torch::arange(3, pixel.options());
  const torch::Tensor corner_x = (pixel.select(1, 0) - 1).clamp(0, width - 4).view({n, 1, 1});
  const torch::Tensor corner_y = (pixel.select(1, 1) - 1).clamp(0, height - 4).view({n, 1, 1});
  const torch::Tensor patches =
      features_at(features, (corner_x + steps.view({1, 1, 3})).expand({n, 3, 3}).reshape(-1),
                  (corner_y + steps.view({1, 3, 1})).expand({n, 3, 3}).reshape(-1))
          .view({n, 9 * dim_});
  const double limit = std::max(height, width) / 4.0;
  const torch::Tensor offset_channels =  // channels 0..15: x, 16..31: y
      desc_offset_[1](gate(desc_offset_[0](patches))).clamp_(-limit, limit);
  const torch::Tensor offsets = offset_channels.view({n, 2, kSamplePoints}).permute({0, 2, 1});

  // grid_sample (bilinear, align_corners, zeros outside the image) of the feature map at the
  // sample points, with the original's round trip through the normalised frame.
  const torch::Tensor grid = 2.0 * (position.unsqueeze(1) + offsets) / extent - 1;
  const torch::Tensor source = ((grid + 1) / 2 * extent).reshape({-1, 2});  // [N M, 2]
  const torch::Tensor low = source.floor();
  const torch::Tensor fraction = source - low;
  // The four corners (dx, dy) = (0, 0), (1, 0), (0, 1), (1, 1) of every sample: [4, N M].
  const torch::Tensor x =
      low.select(1, 0).to(torch::kLong) + torch::tensor({0, 1, 0, 1}, pixel.options()).view({4, 1});
  const torch::Tensor y =
      low.select(1, 1).to(torch::kLong) + torch::tensor({0, 0, 1, 1}, pixel.options()).view({4, 1});
  const torch::Tensor fx = fraction.select(1, 0), fy = fraction.select(1, 1);
  const torch::Tensor weight =
      torch::stack({(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy}) *
      ((x >= 0) & (x < width) & (y >= 0) & (y < height));
  const torch::Tensor corners =
      features_at(features, x.clamp(0, width - 1).view(-1), y.clamp(0, height - 1).view(-1));
  const torch::Tensor sampled =
      (corners.view({4, n * kSamplePoints, dim_}) * weight.unsqueeze(2)).sum(0);
  // sf_conv and SELU, then agg_weights over (sample point, channel).
  const torch::Tensor transformed = gate(sampled.mm(desc_sample_weight_.t()));  // [N M, D]
  const torch::Tensor descriptors =
      F::normalize(transformed.view({n, kSamplePoints * dim_}).mm(desc_aggregation_),
                   F::NormalizeFuncOptions().p(2).dim(1));
  return {descriptors, offsets};
}

Extracted AlikedNet::extract(const torch::Tensor& image, const DetectionOptions& options,
                             const torch::Tensor& allowed) const {
  const DenseMaps maps = dense_maps(image);
  const Keypoints keypoints = detect_keypoints(maps.scores, options, allowed);
  const torch::Tensor pixels = to_pixels(keypoints.normalised, image.size(3), image.size(2));
  return {pixels.cpu(), keypoints.scores.cpu(),
          describe(maps.features, keypoints.normalised).descriptors};
}

}  // namespace matchloc::deep::aliked
