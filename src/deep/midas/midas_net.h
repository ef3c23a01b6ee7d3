// Internal to deep/midas (LibTorch): the MiDaS v2.1 small network (isl-org/MiDaS,
// midas/midas_net_custom.py MidasNet_small with features 64, expand, non_negative) on its
// EfficientNet-Lite3 encoder (gen-efficientnet-pytorch tf_efficientnet_lite3, exportable), and
// MiDaS's own input transform, in pieces that the tests compare with the original's tensors.
#pragma once

#include <torch/torch.h>

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "deep/layers.h"

namespace matchloc::deep::midas {

// The network's input size for an image (MiDaS's Resize(256, 256, keep_aspect_ratio,
// ensure_multiple_of=32, "upper_bound")): one scale min(256 / h, 256 / w) for both sides, each
// side rounded to a multiple of 32 half to even (np.round: 1920x1080 -> 256x128), or down when
// that exceeds 256. InputError when a side rounds to 0 (an image of 16:1 or more).
cv::Size network_size(cv::Size image);

// An 8-bit gray (replicated) or BGR image as MiDaS's transform makes it: RGB / 255 in double,
// resized to network_size with INTER_CUBIC (not clipped), (x - mean) / std, float
// [1, 3, h, w] on `device`.
torch::Tensor input_tensor(const cv::Mat& image, const torch::Device& device);

// The intermediate maps of one forward pass, under the names of the reference tensors.
struct Trace {
  torch::Tensor layer[4];      // pretrained.layer1..4: 32, 48, 136, 384 channels, 1/4 .. 1/32
  torch::Tensor layer_rn[4];   // scratch.layer1_rn..layer4_rn: 64, 128, 256, 512 channels
  torch::Tensor path[4];       // path_1..path_4 (refinenet1..4): 64, 64, 128, 256 channels
  torch::Tensor head_prerelu;  // scratch.output_conv[4], before the final ReLU, [1, 1, H, W]
};

class Network {
 public:
  // Loads MidasNet_small's state dict strictly (all 482 tensors, names and shapes checked;
  // BatchNorm folded into the convolutions); InputError naming the file and tensor otherwise.
  Network(const std::string& weights_path, const torch::Device& device);

  const torch::Device& device() const { return device_; }

  // input: [1, 3, H, W] normalised RGB, H and W multiples of 32. The relative inverse depth
  // [1, H, W] (>= 0); the intermediate maps go to `trace` when given.
  torch::Tensor forward(const torch::Tensor& input, Trace* trace = nullptr) const;

 private:
  // DepthwiseSeparableConv (expand undefined) or InvertedResidual of geffnet, BatchNorms folded.
  struct Block {
    Conv2d expand, depthwise, project;
    bool residual = false;
    torch::Tensor operator()(const torch::Tensor& x) const;
  };
  // ResidualConvUnit_custom without BatchNorm: conv2(relu(conv1(relu(x)))) + x.
  struct ResidualUnit {
    Conv2d conv1, conv2;
    torch::Tensor operator()(const torch::Tensor& x) const;
  };
  // FeatureFusionBlock_custom: [skip + unit1(lateral)] -> unit2 -> x2 (align_corners) -> out_conv.
  struct Fusion {
    ResidualUnit unit1, unit2;  // unit1 unused by refinenet4 (one input)
    Conv2d out_conv;
    torch::Tensor operator()(const torch::Tensor& x, const torch::Tensor& lateral = {}) const;
  };

  static Block load_block(Weights& weights, const std::string& prefix, int64_t in, int64_t out,
                          int64_t kernel, int64_t stride);
  static ResidualUnit load_unit(Weights& weights, const std::string& prefix, int64_t channels);
  static Fusion load_fusion(Weights& weights, const std::string& prefix, int64_t channels,
                            int64_t out);
  std::vector<Conv2d*> convolutions();

  torch::Device device_;
  Conv2d stem_;
  std::vector<Block> stages_[4];  // the blocks of pretrained.layer1 (after the stem) .. layer4
  Conv2d layer_rn_[4];
  Fusion refine_[4];  // refinenet1..4
  Conv2d head_[3];    // output_conv.0, .2, .4
};

}  // namespace matchloc::deep::midas
