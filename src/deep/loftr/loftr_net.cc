#include "deep/loftr/loftr_net.h"

#include <cmath>

namespace matchloc::deep::loftr {
namespace {

constexpr double kBatchNormEps = 1e-5;
constexpr double kAttentionEps = 1e-6;
constexpr double kFpnLeakySlope = 0.01;

Conv2d conv_bn(Weights& weights, const std::string& conv, const std::string& norm,
               const ConvShape& shape) {
  return fold_batch_norm(load_conv(weights, conv, shape), weights, norm, kBatchNormEps);
}

BasicBlock load_block(Weights& weights, const std::string& prefix, int64_t in, int64_t out,
                      int64_t stride) {
  BasicBlock block;
  block.conv1 = conv_bn(weights, prefix + ".conv1", prefix + ".bn1", {in, out, 3, stride, 1});
  block.conv2 = conv_bn(weights, prefix + ".conv2", prefix + ".bn2", {out, out, 3, 1, 1});
  if (stride != 1)
    block.downsample = conv_bn(weights, prefix + ".downsample.0", prefix + ".downsample.1",
                               {in, out, 1, stride, 0});
  return block;
}

EncoderLayer load_encoder_layer(Weights& weights, const std::string& prefix, int64_t dim,
                                int64_t heads, double eps) {
  EncoderLayer layer;
  layer.q = load_linear(weights, prefix + ".q_proj", dim, dim, false);
  layer.k = load_linear(weights, prefix + ".k_proj", dim, dim, false);
  layer.v = load_linear(weights, prefix + ".v_proj", dim, dim, false);
  layer.merge = load_linear(weights, prefix + ".merge", dim, dim, false);
  layer.mlp_in = load_linear(weights, prefix + ".mlp.0", 2 * dim, 2 * dim, false);
  layer.mlp_out = load_linear(weights, prefix + ".mlp.2", 2 * dim, dim, false);
  layer.norm1 = load_layer_norm(weights, prefix + ".norm1", dim, eps);
  layer.norm2 = load_layer_norm(weights, prefix + ".norm2", dim, eps);
  layer.heads = heads;
  return layer;
}

FeatureTransformer load_transformer(Weights& weights, const std::string& prefix, int pairs,
                                    int64_t dim, int64_t heads, double eps) {
  FeatureTransformer transformer;
  for (int l = 0; l < 2 * pairs; ++l)
    transformer.layers.push_back(
        load_encoder_layer(weights, prefix + ".layers." + std::to_string(l), dim, heads, eps));
  return transformer;
}

void to_device(EncoderLayer& layer, const torch::Device& device) {
  for (Linear* linear : {&layer.q, &layer.k, &layer.v, &layer.merge, &layer.mlp_in, &layer.mlp_out})
    deep::to_device(*linear, device);
  deep::to_device(layer.norm1, device);
  deep::to_device(layer.norm2, device);
}

torch::Tensor upsample2(const torch::Tensor& x) {
  return torch::upsample_bilinear2d(x, {2 * x.size(2), 2 * x.size(3)}, /*align_corners=*/true);
}

}  // namespace

NetConfig NetConfig::coarse_student() {
  NetConfig config;
  config.initial_dim = 8;
  config.block_dims = {8, 16, 32, 32};
  config.heads = 1;
  config.coarse_layer_pairs = 2;
  config.layer_norm_eps = 1e-7;
  config.fine_level = false;
  return config;
}

NetConfig NetConfig::outdoor() {
  NetConfig config;
  config.initial_dim = 128;
  config.block_dims = {128, 196, 256};
  config.heads = 8;
  config.coarse_layer_pairs = 4;
  config.layer_norm_eps = 1e-5;
  config.fine_level = true;
  return config;
}

torch::Tensor EncoderLayer::operator()(const torch::Tensor& x, const torch::Tensor& source) const {
  const int64_t n = x.size(0), dim = x.size(2), head_dim = dim / heads;
  const torch::Tensor query = torch::elu(q(x).view({n, -1, heads, head_dim})) + 1;
  const torch::Tensor key = torch::elu(k(source).view({n, -1, heads, head_dim})) + 1;
  // The original divides the values by their count and multiplies the result back (to keep
  // fp16 in range); kept for the same rounding.
  const double length = static_cast<double>(source.size(1));
  const torch::Tensor value = v(source).view({n, -1, heads, head_dim}) / length;
  const torch::Tensor kv = torch::einsum("nshd,nshv->nhdv", {key, value});
  const torch::Tensor z = 1 / (torch::einsum("nlhd,nhd->nlh", {query, key.sum(1)}) + kAttentionEps);
  const torch::Tensor attended = torch::einsum("nlhd,nhdv,nlh->nlhv", {query, kv, z}) * length;
  torch::Tensor message = norm1(merge(attended.reshape({n, -1, dim})));
  message = norm2(mlp_out(torch::relu(mlp_in(torch::cat({x, message}, 2)))));
  return x + message;
}

void FeatureTransformer::operator()(torch::Tensor& f0, torch::Tensor& f1) const {
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const EncoderLayer& layer = layers[l];
    if (l % 2 == 0) {  // self
      f0 = layer(f0, f0);
      f1 = layer(f1, f1);
    } else {  // cross
      f0 = layer(f0, f1);
      f1 = layer(f1, f0);
    }
  }
}

torch::Tensor BasicBlock::operator()(const torch::Tensor& x) const {
  const torch::Tensor y = conv2(conv1(x).relu_());
  const torch::Tensor shortcut = downsample.weight.defined() ? downsample(x) : x;
  return (shortcut + y).relu_();
}

Net::Net(const NetConfig& config, const std::string& weights_path, const torch::Device& device)
    : config_(config), device_(device) {
  Weights weights(weights_path);
  const std::vector<int64_t>& dims = config.block_dims;
  const int levels = static_cast<int>(dims.size());
  stem_ = conv_bn(weights, "backbone.conv1", "backbone.bn1", {1, config.initial_dim, 7, 2, 3});
  int64_t in = config.initial_dim;
  for (int s = 0; s < levels; ++s) {
    const std::string prefix = "backbone.layer" + std::to_string(s + 1);
    const int64_t stride = s == 0 ? 1 : 2;
    stages_.push_back({load_block(weights, prefix + ".0", in, dims[s], stride),
                       load_block(weights, prefix + ".1", dims[s], dims[s], 1)});
    in = dims[s];
  }
  const std::string top = "backbone.layer" + std::to_string(levels) + "_outconv";
  top_outconv_ = load_conv(weights, top, {dims[levels - 1], dims[levels - 1], 1, 1, 0});
  // FPN levels N-1 and N-2 (1-based, as the weights are named): the coarse map upsampled twice.
  for (int level = levels - 1; level >= levels - 2; --level) {
    const std::string prefix = "backbone.layer" + std::to_string(level);
    const int64_t below = dims[level - 1], here = dims[level];
    fpn_.push_back(
        {load_conv(weights, prefix + "_outconv", {below, here, 1, 1, 0}),
         conv_bn(weights, prefix + "_outconv2.0", prefix + "_outconv2.1", {here, here, 3, 1, 1}),
         load_conv(weights, prefix + "_outconv2.3", {here, below, 3, 1, 1})});
  }
  coarse_transformer_ = load_transformer(weights, "loftr_coarse", config.coarse_layer_pairs,
                                         config.d_model(), config.heads, config.layer_norm_eps);
  if (config.fine_level) {
    const int64_t fine = config.fine_dim();
    down_proj_ = load_linear(weights, "fine_preprocess.down_proj", config.d_model(), fine, true);
    merge_feat_ = load_linear(weights, "fine_preprocess.merge_feat", 2 * fine, fine, true);
    fine_transformer_ = load_transformer(weights, "loftr_fine", config.fine_layer_pairs, fine,
                                         config.fine_heads, config.layer_norm_eps);
  }
  weights.expect_all_taken();

  if (device.is_cpu()) return;
  deep::to_device(stem_, device);
  for (auto& stage : stages_)
    for (BasicBlock& block : stage)
      for (Conv2d* conv : {&block.conv1, &block.conv2, &block.downsample})
        deep::to_device(*conv, device);
  deep::to_device(top_outconv_, device);
  for (FpnLevel& level : fpn_)
    for (Conv2d* conv : {&level.lateral, &level.fuse, &level.out}) deep::to_device(*conv, device);
  for (FeatureTransformer* transformer : {&coarse_transformer_, &fine_transformer_})
    for (EncoderLayer& layer : transformer->layers) to_device(layer, device);
  deep::to_device(down_proj_, device);
  deep::to_device(merge_feat_, device);
}

Net::Features Net::backbone(const torch::Tensor& images) const {
  std::vector<torch::Tensor> outputs;  // of every stage
  torch::Tensor x = stem_(images).relu_();
  for (const auto& stage : stages_) {
    for (const BasicBlock& block : stage) x = block(x);
    outputs.push_back(x);
  }
  Features features;
  features.coarse = top_outconv_(outputs.back());
  if (!config_.fine_level) return features;
  torch::Tensor up = features.coarse;
  for (std::size_t l = 0; l < fpn_.size(); ++l) {
    const FpnLevel& level = fpn_[l];
    const torch::Tensor lateral = level.lateral(outputs[outputs.size() - 2 - l]);
    up = level.out(torch::leaky_relu(level.fuse(lateral + upsample2(up)), kFpnLeakySlope));
  }
  features.fine = up;
  return features;
}

torch::Tensor Net::add_position_encoding(const torch::Tensor& coarse) const {
  const int64_t channels = coarse.size(1), h = coarse.size(2), w = coarse.size(3);
  const auto options = coarse.options();
  // temp_bug_fix False: exp(k * (-ln(10000) / d_model // 2)) = exp(-k), k = 0, 2, ..., C/2 - 2.
  const torch::Tensor div = torch::exp(torch::arange(0, channels / 2, 2, options) * -1.0);
  const torch::Tensor x = torch::arange(1, w + 1, options).view({1, 1, w}) * div.view({-1, 1, 1});
  const torch::Tensor y = torch::arange(1, h + 1, options).view({1, h, 1}) * div.view({-1, 1, 1});
  const std::vector<int64_t> size = {channels / 4, h, w};
  const torch::Tensor encoding = torch::stack({x.sin().expand(size), x.cos().expand(size),
                                               y.sin().expand(size), y.cos().expand(size)},
                                              1)
                                     .view({1, channels, h, w});
  return coarse + encoding;
}

torch::Tensor Net::tokens(const torch::Tensor& map) {
  return map.flatten(2).transpose(1, 2).contiguous();
}

torch::Tensor Net::similarity(const torch::Tensor& f0, const torch::Tensor& f1) const {
  const double scale = 1.0 / std::sqrt(static_cast<double>(f0.size(2)));
  // A contiguous right-hand side: OpenBLAS is several times slower on the transposed view.
  return torch::matmul(f0 * scale, (f1 * scale).transpose(1, 2).contiguous());
}

torch::Tensor Net::dual_softmax(const torch::Tensor& similarity) const {
  const torch::Tensor logits = similarity / config_.temperature;
  return torch::softmax(logits, 1) * torch::softmax(logits, 2);
}

CoarseMatches Net::match_coarse(const torch::Tensor& conf, std::pair<int64_t, int64_t> grid0,
                                std::pair<int64_t, int64_t> grid1, double threshold,
                                int64_t border) {
  const auto inside = [&](std::pair<int64_t, int64_t> grid) {
    const auto options = torch::TensorOptions().device(conf.device()).dtype(torch::kInt64);
    const torch::Tensor y = torch::arange(grid.first, options).view({-1, 1});
    const torch::Tensor x = torch::arange(grid.second, options).view({1, -1});
    return (y.ge(border) & y.lt(grid.first - border) & x.ge(border) & x.lt(grid.second - border))
        .flatten();
  };
  // The original masks the whole matrix (threshold, borders, row and column maxima) and takes
  // each row's first surviving column; that is each row's maximum when it is also its column's,
  // found here from the row and column maxima alone (the same unless a row's maximum ties).
  const auto [row_max, row_argmax] = conf[0].max(1);
  const torch::Tensor column_max = conf[0].amax(0);
  const torch::Tensor keep = row_max.gt(threshold) & inside(grid0) &
                             inside(grid1).index_select(0, row_argmax) &
                             row_max.eq(column_max.index_select(0, row_argmax));
  CoarseMatches matches;
  matches.i = keep.nonzero().flatten();
  matches.j = row_argmax.index_select(0, matches.i);
  matches.conf = row_max.index_select(0, matches.i);
  return matches;
}

FineWindows Net::fine_preprocess(const torch::Tensor& fine0, const torch::Tensor& fine1,
                                 const torch::Tensor& coarse0, const torch::Tensor& coarse1,
                                 const torch::Tensor& i, const torch::Tensor& j) const {
  const int64_t window = config_.fine_window, radius = window / 2, area = window * window;
  const int64_t stride = config_.coarse_stride() / config_.fine_stride();
  // The unfold's window of each cell, gathered for the matched cells only: the padded map's
  // flat index of the window's top-left corner plus the offsets within the window.
  const auto windows = [&](const torch::Tensor& fine, const torch::Tensor& ids) {
    const int64_t channels = fine.size(1), padded_width = fine.size(3) + 2 * radius;
    const int64_t grid_width = fine.size(3) / stride;
    const torch::Tensor padded =
        torch::constant_pad_nd(fine[0], {radius, radius, radius, radius}).view({channels, -1});
    const torch::Tensor corner =
        ids.div(grid_width, "floor") * (stride * padded_width) + ids.remainder(grid_width) * stride;
    const torch::Tensor within = torch::arange(window, ids.options());
    const torch::Tensor offsets = (within.view({-1, 1}) * padded_width + within.view({1, -1}));
    const torch::Tensor index = (corner.view({-1, 1}) + offsets.view({1, -1})).flatten();
    return padded.index_select(1, index).view({channels, -1, area}).permute({1, 2, 0});
  };
  const torch::Tensor coarse =
      down_proj_(torch::cat({coarse0[0].index_select(0, i), coarse1[0].index_select(0, j)}, 0));
  const torch::Tensor fine = torch::cat({windows(fine0, i), windows(fine1, j)}, 0);
  const torch::Tensor merged =
      merge_feat_(torch::cat({fine, coarse.unsqueeze(1).expand({-1, area, -1})}, -1));
  const auto halves = merged.chunk(2, 0);
  return {halves[0], halves[1]};
}

torch::Tensor Net::fine_expectation(const FineWindows& windows) const {
  const int64_t area = windows.f0.size(1), channels = windows.f0.size(2);
  const torch::Tensor centre = windows.f0.select(1, area / 2);
  const torch::Tensor similarity = torch::bmm(windows.f1, centre.unsqueeze(2)).squeeze(2);
  const torch::Tensor heat =
      torch::softmax(similarity * (1.0 / std::sqrt(static_cast<double>(channels))), 1);
  // kornia's normalised meshgrid: x along the window's rows, y down its columns, in [-1, 1].
  const int64_t window = config_.fine_window;
  const torch::Tensor steps = torch::linspace(-1, 1, window, heat.options());
  const torch::Tensor grid_x = steps.repeat({window});
  const torch::Tensor grid_y = steps.repeat_interleave(window);
  const auto moments = [&](const torch::Tensor& grid) {
    const torch::Tensor mean = (heat * grid).sum(1);
    const torch::Tensor variance = (heat * grid.square()).sum(1) - mean.square();
    return std::make_pair(mean, variance.clamp_min(1e-10).sqrt());
  };
  const auto [x, std_x] = moments(grid_x);
  const auto [y, std_y] = moments(grid_y);
  return torch::stack({x, y, std_x + std_y}, 1);
}

torch::Tensor Net::fine_offset_px(const torch::Tensor& expectation) const {
  return expectation.slice(1, 0, 2) *
         static_cast<double>(config_.fine_window / 2 * config_.fine_stride());
}

}  // namespace matchloc::deep::loftr
