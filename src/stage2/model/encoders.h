// The refiner's image encoders as torch::nn modules, written by hand for N input channels:
// ResNet-18/34 (BasicBlock) and EfficientNet-B0 (MBConv with squeeze-excitation, SiLU), with
// torchvision's module and parameter names (conv1, bn1, layer1.0.downsample.0, ...;
// features.1.0.block.0.0, ...) so that torchvision-layout state dicts map one to one. forward()
// returns the globally average-pooled feature vector [B, feature_size()].
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>

namespace matchloc::stage2 {

// A Sequential that can sit inside another (children "0", "1", ... as in PyTorch): LibTorch's
// Sequential has a templated forward(), which a Sequential cannot hold.
class ChainImpl : public torch::nn::SequentialImpl {
 public:
  using SequentialImpl::SequentialImpl;
  torch::Tensor forward(torch::Tensor x) { return SequentialImpl::forward(std::move(x)); }
};
TORCH_MODULE(Chain);

class Encoder : public torch::nn::Module {
 public:
  virtual torch::Tensor forward(const torch::Tensor& input) = 0;  // [B, N, H, W] -> [B, F]
  virtual int64_t feature_size() const = 0;
};

// torchvision's BasicBlock: relu(bn2(conv2(relu(bn1(conv1(x))))) + downsample(x)).
class BasicBlockImpl : public torch::nn::Module {
 public:
  BasicBlockImpl(int64_t in, int64_t out, int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr};
  Chain downsample{nullptr};  // conv1x1 + BN when the shape changes
};
TORCH_MODULE(BasicBlock);

class ResNetEncoder : public Encoder {
 public:
  // blocks per layer: {2, 2, 2, 2} for ResNet-18, {3, 4, 6, 3} for ResNet-34.
  ResNetEncoder(int64_t in_channels, const std::vector<int64_t>& blocks);
  torch::Tensor forward(const torch::Tensor& input) override;
  int64_t feature_size() const override { return 512; }

 private:
  torch::nn::Conv2d conv1{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr};
  Chain layer1{nullptr}, layer2{nullptr}, layer3{nullptr}, layer4{nullptr};
};

class EfficientNetB0Encoder : public Encoder {
 public:
  // stochastic_depth: drop probability of the last MBConv block (linear in the block index).
  EfficientNetB0Encoder(int64_t in_channels, double stochastic_depth);
  torch::Tensor forward(const torch::Tensor& input) override;
  int64_t feature_size() const override { return 1280; }

 private:
  Chain features{nullptr};
};

// The encoder of that name (known_encoder_names()); InputError listing the known ones otherwise.
std::shared_ptr<Encoder> make_encoder(const std::string& name, int64_t in_channels,
                                      double stochastic_depth = 0.0);

}  // namespace matchloc::stage2
