#include "deep/layers.h"

namespace matchloc::deep {
namespace {

torch::Tensor moved(const torch::Tensor& tensor, const torch::Device& device) {
  return tensor.defined() ? tensor.to(device) : tensor;
}

}  // namespace

Conv2d load_conv(Weights& weights, const std::string& prefix, const ConvShape& shape) {
  Conv2d conv;
  conv.weight = weights.take(prefix + ".weight",
                             {shape.out, shape.in / shape.groups, shape.kernel, shape.kernel});
  if (shape.bias) conv.bias = weights.take(prefix + ".bias", {shape.out});
  conv.stride = shape.stride;
  conv.padding = shape.padding;
  conv.groups = shape.groups;
  return conv;
}

Conv2d fold_batch_norm(Conv2d conv, Weights& weights, const std::string& prefix, double eps,
                       bool affine) {
  const int64_t channels = conv.weight.size(0);
  const torch::Tensor mean = weights.take(prefix + ".running_mean", {channels});
  const torch::Tensor variance = weights.take(prefix + ".running_var", {channels});
  weights.skip(prefix + ".num_batches_tracked");
  // In double, so that folding adds no rounding beyond the final cast to float.
  torch::Tensor scale = (variance.to(torch::kFloat64) + eps).rsqrt();
  torch::Tensor shift = -mean.to(torch::kFloat64) * scale;
  if (affine) {
    const torch::Tensor gamma = weights.take(prefix + ".weight", {channels}).to(torch::kFloat64);
    const torch::Tensor beta = weights.take(prefix + ".bias", {channels}).to(torch::kFloat64);
    scale = scale * gamma;
    shift = shift * gamma + beta;
  }
  const torch::Tensor bias =
      conv.bias.defined() ? conv.bias.to(torch::kFloat64) * scale + shift : shift;
  conv.weight =
      (conv.weight.to(torch::kFloat64) * scale.view({channels, 1, 1, 1})).to(torch::kFloat32);
  conv.bias = bias.to(torch::kFloat32);
  return conv;
}

Linear load_linear(Weights& weights, const std::string& prefix, int64_t in, int64_t out,
                   bool bias) {
  Linear linear;
  linear.weight = weights.take(prefix + ".weight", {out, in});
  if (bias) linear.bias = weights.take(prefix + ".bias", {out});
  return linear;
}

LayerNorm load_layer_norm(Weights& weights, const std::string& prefix, int64_t dim, double eps) {
  return {weights.take(prefix + ".weight", {dim}), weights.take(prefix + ".bias", {dim}), eps};
}

void to_device(Conv2d& conv, const torch::Device& device) {
  conv.weight = moved(conv.weight, device);
  conv.bias = moved(conv.bias, device);
}

void to_device(Linear& linear, const torch::Device& device) {
  linear.weight = moved(linear.weight, device);
  linear.bias = moved(linear.bias, device);
}

void to_device(LayerNorm& norm, const torch::Device& device) {
  norm.weight = moved(norm.weight, device);
  norm.bias = moved(norm.bias, device);
}

}  // namespace matchloc::deep
