// Internal to deep/aliked (LibTorch): the ALIKED network (Shiaoming/ALIKED, nets/aliked.py and
// nets/blocks.py), its keypoint detection (DKD, nets/soft_detect.py) and the SDDH descriptor
// head, stage by stage so that tests can compare each stage with the original's tensors.
//
// The original builds the dense D-channel feature map at full resolution (the four encoder
// levels upsampled, concatenated and normalised) and computes the score head on it. Both are
// linear in the upsampled levels up to the normalisation, so here the score head's first 1x1
// convolution runs on each level before its upsampling (8 channels upsampled instead of D), and
// the feature map is evaluated only at the pixels the descriptor head reads: per frame this
// saves the D x H x W map (80 MB at 640x480 for t16, page-faulted in anew every frame because
// glibc maps blocks that large on their own).
#pragma once

#include <torch/torch.h>

#include <string>

#include "deep/layers.h"

namespace matchloc::deep::aliked {

// torchvision.ops.deform_conv2d for a 3x3 kernel, stride 1, padding 1, no mask: x [B, Cin, h, w],
// offset [B, 18, h, w] where channel 2k is the y and 2k+1 the x offset of tap k = 3 ky + kx,
// weight [Cout, Cin, 3, 3], bias [Cout] or undefined. Samples bilinearly, zero outside the map.
torch::Tensor deform_conv3x3(const torch::Tensor& x, const torch::Tensor& offset,
                             const torch::Tensor& weight, const torch::Tensor& bias = {});

// What the dense feature map is made of: the encoder's four levels reduced to D / 4 channels
// (conv1..conv4 and SELU) on the padded image; the map at a pixel is level 0 there and levels
// 1..3 upsampled bilinearly (align_corners) to it, concatenated and L2-normalised.
struct FeaturePyramid {
  torch::Tensor levels[4];        // [h_k, w_k, D / 4], channels last; level 0 at full resolution
  int64_t top = 0, left = 0;      // where the image starts in the padded frame
  int64_t height = 0, width = 0;  // the image's size
};

struct DenseMaps {
  torch::Tensor scores;  // [1, 1, H, W] after the sigmoid
  FeaturePyramid features;
};

// The original's L2-normalised dense feature map at the integer pixels (x[i], y[i]) of the
// image (long tensors [P], inside the image): [P, D].
torch::Tensor features_at(const FeaturePyramid& features, const torch::Tensor& x,
                          const torch::Tensor& y);

struct Keypoints {
  torch::Tensor normalised;  // [N, 2] (x, y), x_n = 2 x / (W - 1) - 1 (align_corners frame)
  torch::Tensor scores;      // [N], the score map sampled at the sub-pixel keypoints
};

struct Descriptors {
  torch::Tensor descriptors;  // [N, D], L2-normalised
  torch::Tensor offsets;      // [N, 16, 2] (x, y) pixel offsets of the sample points
};

// What the matcher keeps of a frame.
struct Extracted {
  torch::Tensor keypoints;    // [N, 2] (x, y) pixels, CPU
  torch::Tensor scores;       // [N], CPU
  torch::Tensor descriptors;  // [N, D] on the model's device
};

struct DetectionOptions {
  float score_threshold = 0.2f;
  int64_t max_keypoints = 5000;  // threshold mode: the strongest this many
  int64_t top_k = -1;            // > 0: the top_k strongest NMS peaks instead of the threshold
};

// DKD: 5x5 NMS (with the original's two extra suppression rounds), a 2-pixel border, the
// threshold or top-k selection, then the 5x5 soft-argmax refinement (temperature 0.1).
// scores: [1, 1, H, W]. allowed: bool [H, W] or undefined; peaks and refined keypoints outside it
// are dropped.
Keypoints detect_keypoints(const torch::Tensor& scores, const DetectionOptions& options,
                           const torch::Tensor& allowed = {});

// Normalised keypoints to pixels of a width x height image, as ALIKED.run does.
torch::Tensor to_pixels(const torch::Tensor& normalised, int64_t width, int64_t height);

class AlikedNet {
 public:
  // variant "t16" or "n16"; InputError for another variant, or naming the file when the weights
  // are not exactly that variant's state dict (BatchNorm is folded into the convolutions here).
  AlikedNet(const std::string& weights_path, const std::string& variant,
            const torch::Device& device);

  int64_t descriptor_size() const { return dim_; }

  // image: [1, 3, H, W] RGB or [1, 1, H, W] gray (as three equal RGB channels), values in 0..1.
  DenseMaps dense_maps(const torch::Tensor& image) const;
  // SDDH at the normalised keypoints of detect_keypoints on these features.
  Descriptors describe(const FeaturePyramid& features, const torch::Tensor& keypoints) const;
  // All of the above for one image; allowed as for detect_keypoints.
  Extracted extract(const torch::Tensor& image, const DetectionOptions& options,
                    const torch::Tensor& allowed = {}) const;

 private:
  // A 3x3 convolution of the encoder with its BatchNorm folded in; deformable where `offset` is
  // loaded (blocks 3 and 4).
  struct EncoderConv {
    Conv2d conv;
    Conv2d offset;
    torch::Tensor operator()(const torch::Tensor& x) const;
  };
  struct ResBlock {
    EncoderConv conv1, conv2;
    Conv2d downsample;
    torch::Tensor operator()(const torch::Tensor& x) const;
  };
  EncoderConv load_encoder_conv(Weights& weights, const std::string& block, int index, int64_t in,
                                int64_t out, bool deformable) const;
  ResBlock load_res_block(Weights& weights, const std::string& block, int64_t in, int64_t out,
                          bool deformable) const;
  void to(const torch::Device& device);
  Descriptors describe_block(const FeaturePyramid& features, const torch::Tensor& keypoints) const;

  int64_t dim_ = 0;
  Conv2d block1_conv1_, block1_conv1_gray_, block1_conv2_;
  ResBlock block2_, block3_, block4_;
  Conv2d reduce_[4];  // conv1..conv4: each level to dim / 4 channels
  // score_head.0 split by the level its input channels come from, then .2, .4, .6.
  Conv2d score_first_[4];
  Conv2d score_head_[3];
  // desc_head.offset_conv.0 (3x3 valid) as a matrix [2 M, 9 D] over patches in (ky, kx, d) order,
  // and .2 (1x1) as [2 M, 2 M].
  Linear desc_offset_[2];
  torch::Tensor desc_sample_weight_;  // sf_conv as [D, D]
  torch::Tensor desc_aggregation_;    // agg_weights [M, D, D] as [M D, D]
};

}  // namespace matchloc::deep::aliked
