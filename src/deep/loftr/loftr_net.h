// Internal to deep/loftr (LibTorch): the LoFTR network of zju3dv/LoFTR, one implementation for
// both models matchloc ships: the reduced coarse-only student of Kolkir/Coarse_LoFTR_TRT
// (ResNetFPN_16_4, 32 channels) and the full outdoor configuration (ResNetFPN_8_2, 256 channels,
// fine level). Every stage is a separate call so that tests compare each against the original's
// tensors; the names of the weights are the original state-dict names.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "deep/layers.h"

namespace matchloc::deep::loftr {

struct NetConfig {
  int64_t initial_dim = 0;
  // Channels of layer1..layerN (layer1 stride 1, every later one stride 2): the coarse map is
  // at 1 / 2^N with block_dims.back() channels, the fine map two FPN levels up (1 / 2^(N-2)).
  std::vector<int64_t> block_dims;
  int64_t heads = 0;           // coarse transformer
  int coarse_layer_pairs = 0;  // ('self', 'cross') repeated
  double layer_norm_eps = 1e-5;
  bool fine_level = false;  // FinePreprocess, fine transformer, FineMatching
  int64_t fine_heads = 8;
  int fine_layer_pairs = 1;
  int64_t fine_window = 5;
  double temperature = 0.1;  // dual softmax

  int64_t d_model() const { return block_dims.back(); }
  int64_t fine_dim() const { return block_dims[block_dims.size() - 3]; }
  int coarse_stride() const { return 1 << block_dims.size(); }
  int fine_stride() const { return coarse_stride() / 4; }

  // Kolkir's student (coarse_loftr.safetensors): dims 8/16/32/32, 1 head, LayerNorm eps 1e-7.
  static NetConfig coarse_student();
  // zju3dv's outdoor configuration (outdoor_ds.ckpt layout): dims 128/196/256, 8 heads.
  static NetConfig outdoor();
};

// A linear-attention encoder layer (LoFTREncoderLayer with LinearAttention).
struct EncoderLayer {
  Linear q, k, v, merge, mlp_in, mlp_out;
  LayerNorm norm1, norm2;
  int64_t heads = 1;

  // x [N, L, C] attends to source [N, S, C]; returns x + message.
  torch::Tensor operator()(const torch::Tensor& x, const torch::Tensor& source) const;
};

// 'self', 'cross' layers in turn; a cross layer updates f0 first, then f1 from the new f0.
struct FeatureTransformer {
  std::vector<EncoderLayer> layers;

  void operator()(torch::Tensor& f0, torch::Tensor& f1) const;
};

struct BasicBlock {
  Conv2d conv1, conv2, downsample;  // downsample undefined (no weight) at stride 1

  torch::Tensor operator()(const torch::Tensor& x) const;
};

// The original coarse-match rule: conf > threshold, `border` cells removed at every edge of both
// grids, mutual maximum of row and column; ordered by i.
struct CoarseMatches {
  torch::Tensor i, j;  // int64 [M]: token indices y * w + x
  torch::Tensor conf;  // float [M]
};

struct FineWindows {
  torch::Tensor f0, f1;  // [M, window^2, fine_dim]
};

class Net {
 public:
  // Strict loading (every tensor of the file used, every tensor of the model present with its
  // shape), BatchNorm folded into the convolutions; InputError naming the file otherwise.
  Net(const NetConfig& config, const std::string& weights_path,
      const torch::Device& device = torch::kCPU);

  const NetConfig& config() const { return config_; }
  const torch::Device& device() const { return device_; }

  struct Features {
    torch::Tensor coarse;  // [N, d_model, H / coarse_stride, W / coarse_stride]
    // [N, fine_dim, H / fine_stride, W / fine_stride], only with a fine level (the student's
    // 1/4 map feeds nothing, so it is not computed).
    torch::Tensor fine;
  };
  // images [N, 1, H, W], H and W multiples of the coarse stride.
  Features backbone(const torch::Tensor& images) const;

  // The sine encoding of the original (temp_bug_fix False, positions from 1) added to an NCHW
  // map.
  torch::Tensor add_position_encoding(const torch::Tensor& coarse) const;
  // [N, C, h, w] -> [N, h * w, C] (token y * w + x).
  static torch::Tensor tokens(const torch::Tensor& map);
  // The coarse transformer on the tokens of the two images, in place.
  void transform(torch::Tensor& f0, torch::Tensor& f1) const { coarse_transformer_(f0, f1); }
  // f0 f1^T / d_model, before the temperature: [N, L, S].
  torch::Tensor similarity(const torch::Tensor& f0, const torch::Tensor& f1) const;
  // softmax(sim / T, 1) * softmax(sim / T, 2).
  torch::Tensor dual_softmax(const torch::Tensor& similarity) const;

  // On conf [1, L, S] of grids of grid0 = (h0, w0) and grid1 = (h1, w1) cells.
  static CoarseMatches match_coarse(const torch::Tensor& conf, std::pair<int64_t, int64_t> grid0,
                                    std::pair<int64_t, int64_t> grid1, double threshold,
                                    int64_t border = 2);

  // FinePreprocess for the matches (i, j) of one pair: window^2 fine features around each cell
  // (unfold with stride fine/coarse and zero padding), merged with the coarse tokens.
  // fine0, fine1 [1, fine_dim, hf, wf]; coarse0, coarse1 [1, L, d_model] (transformer output).
  FineWindows fine_preprocess(const torch::Tensor& fine0, const torch::Tensor& fine1,
                              const torch::Tensor& coarse0, const torch::Tensor& coarse1,
                              const torch::Tensor& i, const torch::Tensor& j) const;
  void fine_transform(FineWindows& windows) const { fine_transformer_(windows.f0, windows.f1); }
  // FineMatching: [M, 3] = expected (x, y) of the window centre of image 0 in image 1's window,
  // in [-1, 1] window units, and the summed standard deviations.
  torch::Tensor fine_expectation(const FineWindows& windows) const;
  // The expectation's offset in image pixels: (x, y) * (window / 2) * fine_stride.
  torch::Tensor fine_offset_px(const torch::Tensor& expectation) const;

 private:
  NetConfig config_;
  torch::Device device_;
  Conv2d stem_;
  std::vector<std::vector<BasicBlock>> stages_;
  Conv2d top_outconv_;
  struct FpnLevel {
    Conv2d lateral, fuse, out;  // layerN_outconv; layerN_outconv2.0 (+ folded BN .1) and .3
  };
  std::vector<FpnLevel> fpn_;  // from the level below the top, downwards
  FeatureTransformer coarse_transformer_;
  Linear down_proj_, merge_feat_;
  FeatureTransformer fine_transformer_;
};

}  // namespace matchloc::deep::loftr
