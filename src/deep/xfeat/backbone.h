// Internal to deep/xfeat (LibTorch): the XFeat network (XFeatModel.forward of the original) on
// two runtimes that give the same raw outputs: LibTorch from the state dict in safetensors, for
// any size, and cv::dnn from the ONNX export, fixed at 640x480.
#pragma once

#include <torch/torch.h>

#include <mutex>
#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

#include "deep/layers.h"

namespace matchloc::deep::xfeat {

// What XFeatModel.forward returns for a [1, 1, H, W] image.
struct RawOutputs {
  torch::Tensor feats;            // [1, 64, H/8, W/8], not yet L2-normalised
  torch::Tensor keypoint_logits;  // [1, 65, H/8, W/8]: 64 pixels of each 8x8 cell and a dustbin
  torch::Tensor heatmap;          // [1, 1, H/8, W/8]: reliability, after the sigmoid
};

class Backbone {
 public:
  virtual ~Backbone() = default;
  // image: float [1, 1, H, W], gray / 255, H and W multiples of 32, on the backbone's device.
  virtual RawOutputs forward(const torch::Tensor& image) const = 0;
};

class TorchBackbone final : public Backbone {
 public:
  // Strict loading: InputError naming the file for a missing, unexpected or misshapen tensor.
  TorchBackbone(const std::string& weights_path, const torch::Device& device);
  RawOutputs forward(const torch::Tensor& image) const override;

 private:
  using Block = std::vector<Conv2d>;  // convolutions with BatchNorm folded in, each then ReLU

  Conv2d skip1_;
  Block block1_, block2_, block3_, block4_, block5_;
  Block fusion_, heatmap_head_, keypoint_head_;  // each ends with a plain conv (no ReLU)
};

class OnnxBackbone final : public Backbone {
 public:
  static constexpr int kWidth = 640, kHeight = 480;  // the export's fixed input size

  // InputError naming the file when it is missing, not ONNX, or lacks XFeat's outputs.
  explicit OnnxBackbone(const std::string& onnx_path);
  // image must be [1, 1, 480, 640] on the CPU; the outputs share cv::dnn's result buffers.
  RawOutputs forward(const torch::Tensor& image) const override;

 private:
  mutable cv::dnn::Net net_;  // forward() changes the net's state: one caller at a time
  mutable std::mutex mutex_;
};

}  // namespace matchloc::deep::xfeat
