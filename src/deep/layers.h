// Internal to deep/ (LibTorch): the few layer types the ported networks are made of, as plain
// weight holders with a forward call, loaded from Weights under the original state-dict names.
// BatchNorm in eval mode is an affine map per channel, so it is folded into the convolution
// before it once at load time instead of being applied on every frame.
#pragma once

#include <torch/torch.h>

#include <string>

#include "deep/weights.h"

namespace matchloc::deep {

struct Conv2d {
  torch::Tensor weight;  // [out, in / groups, kh, kw]
  torch::Tensor bias;    // [out], or undefined
  int64_t stride = 1;
  int64_t padding = 0;
  int64_t groups = 1;

  torch::Tensor operator()(const torch::Tensor& x) const {
    return torch::conv2d(x, weight, bias, stride, padding, /*dilation=*/1, groups);
  }
};

struct ConvShape {
  int64_t in = 0, out = 0, kernel = 1, stride = 1, padding = 0;
  bool bias = false;
  int64_t groups = 1;  // in / groups input channels per output (groups = in: depthwise)
};

// `prefix.weight` [out, in / groups, k, k] and, when shape.bias, `prefix.bias` [out].
Conv2d load_conv(Weights& weights, const std::string& prefix, const ConvShape& shape);

// Folds the eval-mode BatchNorm2d `prefix` (running_mean, running_var and, when affine, weight
// and bias; num_batches_tracked skipped) into `conv`: conv then BN equals the returned conv.
Conv2d fold_batch_norm(Conv2d conv, Weights& weights, const std::string& prefix, double eps,
                       bool affine = true);

struct Linear {
  torch::Tensor weight;  // [out, in]
  torch::Tensor bias;    // [out], or undefined

  torch::Tensor operator()(const torch::Tensor& x) const { return torch::linear(x, weight, bias); }
};

Linear load_linear(Weights& weights, const std::string& prefix, int64_t in, int64_t out, bool bias);

struct LayerNorm {
  torch::Tensor weight, bias;  // [dim]
  double eps = 1e-5;

  torch::Tensor operator()(const torch::Tensor& x) const {
    return torch::layer_norm(x, {weight.size(0)}, weight, bias, eps);
  }
};

LayerNorm load_layer_norm(Weights& weights, const std::string& prefix, int64_t dim, double eps);

// Moves every tensor of a loaded layer to `device` (weights are loaded on the CPU).
void to_device(Conv2d& conv, const torch::Device& device);
void to_device(Linear& linear, const torch::Device& device);
void to_device(LayerNorm& norm, const torch::Device& device);

}  // namespace matchloc::deep
