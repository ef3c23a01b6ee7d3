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

// A frame's fnet features as both sides of a correlation, cell-major ([cells, 128], row-major
// cells of the 1/8 grid) at the pyramid's 4 levels: level l pooled l times by avg_pool2d(2, 2).
// Pooling a correlation map over b's cells equals correlating with b's pooled features (both
// are linear), so these are all a frame contributes to the original CorrBlock's pyramid.
struct CorrelationFeatures {
  std::vector<torch::Tensor> levels;  // [h_l * w_l, 128] each
  std::vector<int64_t> heights, widths;
};

// The per-frame part of a pair, at 1/8 of the padded image.
struct Encoding {
  CorrelationFeatures correlation;  // from fnet
  // From cnet, only when asked for (a frame that a flow starts from):
  torch::Tensor hidden;         // the GRU's initial state tanh(cnet[:96]), [1, 96, h, w]
  torch::Tensor context_gates;  // what relu(cnet[96:]) and the biases add to the GRU's z, r
                                // and q convolutions, the same in every iteration [1, 288, h, w]
};

// The original CorrBlock (4 levels, radius 3) from a to b: for each of a's cells,
// corr = fmap_a . fmap_b / sqrt(128) over b's cells, pooled per level, looked up in a window
// around where the cell is thought to be in b.
class CorrelationPyramid {
 public:
  static constexpr int kLevels = 4;
  static constexpr int kRadius = 3;
  static constexpr int kChannels = kLevels * (2 * kRadius + 1) * (2 * kRadius + 1);  // 196

  static CorrelationFeatures features(const torch::Tensor& fmap);  // fmap: [1, 128, h, w]

  CorrelationPyramid(const CorrelationFeatures& a, const CorrelationFeatures& b);

  // The 196 correlation features at `coords` ([1, 2, h, w], x then y, in 1/8-grid pixels of b):
  // per level a 7x7 window, channel a*7 + b sampling (x + d[a], y + d[b]), d = -3..3,
  // bilinear with zeros outside, as grid_sample(align_corners=True). [1, 196, h, w].
  // On the CPU the correlations are computed where they are sampled, 4 x 64 dot products a
  // cell (its 49 offsets are whole cells, so one 8x8 grid of bilinear corners per level),
  // instead of materialising the h*w x h*w volume (about 200 MB a direction at KITTI size,
  // freshly page-faulted for every pair); elsewhere it is lookup_by_grid_sample.
  torch::Tensor lookup(const torch::Tensor& coords) const;
  // The original's way: each level materialised as [h*w, 1, h_l, w_l] and read by grid_sample.
  torch::Tensor lookup_by_grid_sample(const torch::Tensor& coords) const;

 private:
  torch::Tensor volume(int level) const;  // [h*w, 1, h_l, w_l]
  torch::Tensor lookup_on_cpu(const torch::Tensor& coords) const;

  CorrelationFeatures queries_, keys_;  // a's (level 0 used) and b's
  std::vector<torch::Tensor> volumes_;  // off the CPU: each level's volume, made once
};

class Network {
 public:
  // Loads raft-small weights strictly (every tensor used, each of the right shape);
  // InputError naming the file otherwise.
  Network(const std::string& weights_path, const torch::Device& device);

  const torch::Device& device() const { return device_; }

  // image: [1, 3, H, W] RGB 0..255, H and W multiples of 8. The raw encoder outputs.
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
