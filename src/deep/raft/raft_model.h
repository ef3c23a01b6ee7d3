// Internal to deep/raft (LibTorch): the RAFT-small network of princeton-vl/RAFT (core/raft.py
// with args.small), split into its per-frame part (the encoders) and its per-pair part (the
// correlation pyramid and the recurrent updates), so that a frame shared by two pairs is encoded
// once.
#pragma once

#include <torch/torch.h>

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "deep/layers.h"

namespace matchloc::deep::raft {

// InputPadder of the RAFT repository (its default "sintel" mode): replicate padding to a
// multiple of 8, split evenly between the two sides (the odd pixel at the right and bottom).
struct Padding {
  int left = 0, right = 0, top = 0, bottom = 0;
  explicit Padding(cv::Size image);
  cv::Size padded(cv::Size image) const;
};

// An 8-bit gray (replicated) or BGR image as the network's input: RGB float [1, 3, H, W] with
// values 0..255, padded as `padding` says.
torch::Tensor image_tensor(const cv::Mat& image, const Padding& padding,
                           const torch::Device& device);

// The per-frame part of a pair, at 1/8 of the padded image.
struct Encoding {
  torch::Tensor features;  // fnet, [1, 128, h, w]
  // From cnet, only when asked for (a frame that a flow starts from):
  torch::Tensor hidden;         // the GRU's initial state tanh(cnet[:96]), [1, 96, h, w]
  torch::Tensor context_gates;  // what relu(cnet[96:]) and the biases add to the GRU's z, r
                                // and q convolutions, the same in every iteration [1, 288, h, w]
};

// The all-pairs correlation of a's features with b's, fmap_a^T fmap_b / sqrt(128), and its
// pooled levels: level l is [h*w, 1, h_b / 2^l, w_b / 2^l] (avg_pool2d(2, 2) of level l - 1).
class CorrelationPyramid {
 public:
  static constexpr int kLevels = 4;
  static constexpr int kRadius = 3;
  static constexpr int kChannels = kLevels * (2 * kRadius + 1) * (2 * kRadius + 1);  // 196

  CorrelationPyramid(const torch::Tensor& features_a, const torch::Tensor& features_b);
  // The 196 correlation features at `coords` ([1, 2, h, w], x then y, in 1/8-grid pixels of b):
  // per level a 7x7 window, channel a*7 + b sampling (x + d[a], y + d[b]), d = -3..3,
  // bilinear with zeros outside (grid_sample, align_corners=True). [1, 196, h, w].
  torch::Tensor lookup(const torch::Tensor& coords) const;

 private:
  std::vector<torch::Tensor> levels_;
  torch::Tensor offsets_;  // [1, 7, 7, 2]: offsets_[0][a][b] = (d[a], d[b])
};

class Network {
 public:
  // Loads raft-small weights strictly (every tensor used, each of the right shape);
  // InputError naming the file otherwise.
  Network(const std::string& weights_path, const torch::Device& device);

  const torch::Device& device() const { return device_; }

  // image: [1, 3, H, W] RGB 0..255, H and W multiples of 8. The raw encoder outputs, for tests.
  torch::Tensor features(const torch::Tensor& image) const;  // [1, 128, H/8, W/8]
  torch::Tensor context(const torch::Tensor& image) const;   // [1, 160, H/8, W/8]

  Encoding encode(const torch::Tensor& image, bool with_context) const;

  // The 1/8-grid flow from a (encoded with context) to b after `iterations` updates starting
  // from zero flow, [1, 2, h, w]; each iteration's flow is appended to `each` when given.
  torch::Tensor flow(const Encoding& a, const CorrelationPyramid& correlation, int iterations,
                     std::vector<torch::Tensor>* each = nullptr) const;

 private:
  struct Bottleneck {
    Conv2d conv1, conv2, conv3, downsample;  // downsample only where the block strides
  };
  struct Encoder {
    bool instance_norm = false;
    Conv2d conv1, conv2;
    std::vector<Bottleneck> blocks;
    torch::Tensor operator()(const torch::Tensor& normalised) const;
  };
  static Encoder load_encoder(Weights& weights, const std::string& prefix, int64_t out,
                              bool instance_norm);

  torch::Device device_;
  Encoder fnet_, cnet_;
  // SmallMotionEncoder
  Conv2d convc1_, convf1_, convf2_, motion_conv_;
  // ConvGRU, its convolutions split by input: [h, motion] per iteration and relu(context) once.
  Conv2d gates_zr_, gate_q_, context_gates_;
  // FlowHead
  Conv2d head1_, head2_;
};

// coords_grid of the original: [1, 2, h, w], channel 0 = x, 1 = y (pixels of the 1/8 grid).
torch::Tensor coordinate_grid(int64_t h, int64_t w, const torch::Device& device);

// upflow8: the flow at 8x the resolution (bilinear, align_corners=True) times 8.
torch::Tensor upflow8(const torch::Tensor& flow);

}  // namespace matchloc::deep::raft
