#include "stage2/model/encoders.h"

#include "core/error.h"
#include "stage2/model/refiner_options.h"

namespace matchloc::stage2 {
namespace {

namespace nn = torch::nn;

nn::Conv2d conv(int64_t in, int64_t out, int64_t kernel, int64_t stride, int64_t groups = 1) {
  nn::Conv2d layer(nn::Conv2dOptions(in, out, kernel)
                       .stride(stride)
                       .padding((kernel - 1) / 2)
                       .groups(groups)
                       .bias(false));
  nn::init::kaiming_normal_(layer->weight, 0.0, torch::kFanOut, torch::kReLU);
  return layer;
}

// Conv + BN (+ activation) as torchvision's Conv2dNormActivation: children "0" and "1".
Chain conv_norm(int64_t in, int64_t out, int64_t kernel, int64_t stride, int64_t groups = 1) {
  return Chain(conv(in, out, kernel, stride, groups), nn::BatchNorm2d(out));
}

Chain conv_norm_silu(int64_t in, int64_t out, int64_t kernel, int64_t stride, int64_t groups = 1) {
  Chain layers = conv_norm(in, out, kernel, stride, groups);
  layers->push_back(nn::SiLU());
  return layers;
}

// torchvision's SqueezeExcitation: x * sigmoid(fc2(silu(fc1(avgpool(x))))).
class SqueezeExcitationImpl : public nn::Module {
 public:
  SqueezeExcitationImpl(int64_t channels, int64_t squeezed)
      : fc1(register_module("fc1", nn::Conv2d(nn::Conv2dOptions(channels, squeezed, 1)))),
        fc2(register_module("fc2", nn::Conv2d(nn::Conv2dOptions(squeezed, channels, 1)))) {}
  torch::Tensor forward(const torch::Tensor& x) {
    const torch::Tensor scale = torch::adaptive_avg_pool2d(x, {1, 1});
    return x * torch::sigmoid(fc2(torch::silu(fc1(scale))));
  }

 private:
  nn::Conv2d fc1, fc2;
};
TORCH_MODULE(SqueezeExcitation);

// torchvision's MBConv: [expand 1x1] -> depthwise kxk -> SE -> project 1x1 (no activation),
// with the residual (and stochastic depth, "row" mode) when stride 1 and in == out.
class MBConvImpl : public nn::Module {
 public:
  MBConvImpl(int64_t expand_ratio, int64_t kernel, int64_t stride, int64_t in, int64_t out,
             double drop_probability)
      : residual_(stride == 1 && in == out), drop_probability_(drop_probability) {
    const int64_t expanded = in * expand_ratio;
    Chain layers;
    if (expanded != in) layers->push_back(conv_norm_silu(in, expanded, 1, 1));
    layers->push_back(conv_norm_silu(expanded, expanded, kernel, stride, expanded));
    layers->push_back(SqueezeExcitation(expanded, std::max<int64_t>(1, in / 4)));
    layers->push_back(conv_norm(expanded, out, 1, 1));
    block = register_module("block", layers);
  }

  torch::Tensor forward(const torch::Tensor& x) {
    torch::Tensor y = block->forward(x);
    if (!residual_) return y;
    if (is_training() && drop_probability_ > 0) {
      const double survival = 1.0 - drop_probability_;
      const torch::Tensor keep =
          torch::empty({x.size(0), 1, 1, 1}, x.options()).bernoulli_(survival) / survival;
      y = y * keep;
    }
    return y + x;
  }

 private:
  bool residual_;
  double drop_probability_;
  Chain block{nullptr};
};
TORCH_MODULE(MBConv);

void init_batch_norms(nn::Module& module) {
  for (auto& child : module.modules(/*include_self=*/false))
    if (auto* norm = child->as<nn::BatchNorm2d>()) {
      nn::init::ones_(norm->weight);
      nn::init::zeros_(norm->bias);
    }
}

}  // namespace

BasicBlockImpl::BasicBlockImpl(int64_t in, int64_t out, int64_t stride)
    : conv1(register_module("conv1", conv(in, out, 3, stride))),
      conv2(register_module("conv2", conv(out, out, 3, 1))),
      bn1(register_module("bn1", nn::BatchNorm2d(out))),
      bn2(register_module("bn2", nn::BatchNorm2d(out))) {
  if (stride != 1 || in != out)
    downsample = register_module("downsample", conv_norm(in, out, 1, stride));
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  const torch::Tensor y = bn2(conv2(torch::relu(bn1(conv1(x)))));
  return torch::relu(y + (downsample ? downsample->forward(x) : x));
}

ResNetEncoder::ResNetEncoder(int64_t in_channels, const std::vector<int64_t>& blocks)
    : conv1(register_module("conv1", conv(in_channels, 64, 7, 2))),
      bn1(register_module("bn1", nn::BatchNorm2d(64))) {
  const int64_t widths[4] = {64, 128, 256, 512};
  Chain* layers[4] = {&layer1, &layer2, &layer3, &layer4};
  int64_t in = 64;
  for (int index = 0; index < 4; ++index) {
    Chain layer;
    for (int64_t block = 0; block < blocks.at(index); ++block) {
      layer->push_back(BasicBlock(in, widths[index], block == 0 && index > 0 ? 2 : 1));
      in = widths[index];
    }
    *layers[index] = register_module("layer" + std::to_string(index + 1), layer);
  }
  init_batch_norms(*this);
}

torch::Tensor ResNetEncoder::forward(const torch::Tensor& input) {
  torch::Tensor x = torch::relu(bn1(conv1(input)));
  x = torch::max_pool2d(x, 3, 2, 1);
  x = layer4->forward(layer3->forward(layer2->forward(layer1->forward(x))));
  return torch::adaptive_avg_pool2d(x, {1, 1}).flatten(1);
}

EfficientNetB0Encoder::EfficientNetB0Encoder(int64_t in_channels, double stochastic_depth) {
  struct Stage {
    int64_t expand_ratio, kernel, stride, out, blocks;
  };
  const Stage stages[] = {{1, 3, 1, 16, 1},  {6, 3, 2, 24, 2},  {6, 5, 2, 40, 2}, {6, 3, 2, 80, 3},
                          {6, 5, 1, 112, 3}, {6, 5, 2, 192, 4}, {6, 3, 1, 320, 1}};
  int64_t total_blocks = 0;
  for (const Stage& stage : stages) total_blocks += stage.blocks;
  Chain layers;
  layers->push_back(conv_norm_silu(in_channels, 32, 3, 2));
  int64_t in = 32, block_index = 0;
  for (const Stage& stage : stages) {
    Chain blocks;
    for (int64_t block = 0; block < stage.blocks; ++block, ++block_index) {
      const double drop = stochastic_depth * static_cast<double>(block_index) / total_blocks;
      blocks->push_back(MBConv(stage.expand_ratio, stage.kernel, block == 0 ? stage.stride : 1, in,
                               stage.out, drop));
      in = stage.out;
    }
    layers->push_back(blocks);
  }
  layers->push_back(conv_norm_silu(in, 1280, 1, 1));
  features = register_module("features", layers);
  init_batch_norms(*this);
}

torch::Tensor EfficientNetB0Encoder::forward(const torch::Tensor& input) {
  return torch::adaptive_avg_pool2d(features->forward(input), {1, 1}).flatten(1);
}

std::shared_ptr<Encoder> make_encoder(const std::string& name, int64_t in_channels,
                                      double stochastic_depth) {
  if (name == "resnet18")
    return std::make_shared<ResNetEncoder>(in_channels, std::vector<int64_t>{2, 2, 2, 2});
  if (name == "resnet34")
    return std::make_shared<ResNetEncoder>(in_channels, std::vector<int64_t>{3, 4, 6, 3});
  if (name == "efficientnet-b0")
    return std::make_shared<EfficientNetB0Encoder>(in_channels, stochastic_depth);
  throw InputError("refiner encoder",
                   "'" + name + "' is unknown (known: " + known_encoder_names_text() + ")");
}

}  // namespace matchloc::stage2
