#include "deep/xfeat/detection.h"

#include <opencv2/imgproc.hpp>

#include "deep/tensor_image.h"

namespace matchloc::deep::xfeat {
namespace {

// Max over the 5x5 window around each pixel, the borders ignored (max_pool2d(5, 1, 2)). On the
// CPU OpenCV's separable dilation gives the same maxima some 50 times faster than max_pool2d.
torch::Tensor window_maximum(const torch::Tensor& map) {
  if (!map.is_cpu()) return torch::max_pool2d(map, 5, 1, 2);
  torch::Tensor maximum = torch::empty_like(map);
  cv::dilate(tensor_as_mat(map.view({map.size(2), map.size(3)})),
             tensor_as_mat(maximum.view({map.size(2), map.size(3)})),
             cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  return maximum;
}

enum GridSampleMode : int64_t { kBilinear = 0, kNearest = 1, kBicubic = 2 };

// grid_sample(align_corners=False, zero padding) of map [1, C, h, w] at the points, given as the
// original's grid: 2 x / (W - 1) - 1, 2 y / (H - 1) - 1 with W, H the image size (not the
// map's). Returns [C, N].
torch::Tensor sample(const torch::Tensor& map, const torch::Tensor& grid, GridSampleMode mode) {
  return torch::grid_sampler(map, grid, mode, /*padding_mode=*/0, /*align_corners=*/false)
      .view({map.size(1), grid.size(1)});
}

}  // namespace

Detections detect_and_compute(const RawOutputs& raw, const DetectionOptions& options,
                              const torch::Tensor& allowed) {
  const int64_t height = 8 * raw.heatmap.size(2), width = 8 * raw.heatmap.size(3);
  // Probability of each pixel of its 8x8 cell, the dustbin dropped: channel ky * 8 + kx of
  // cell (x, y) is pixel (8x + kx, 8y + ky).
  const torch::Tensor probability =
      torch::pixel_shuffle(torch::softmax(raw.keypoint_logits, 1).narrow(1, 0, 64), 8);
  const torch::Tensor peaks =
      probability.eq(window_maximum(probability)).logical_and_(probability.gt(options.threshold));
  torch::Tensor yx = peaks.view({height, width}).nonzero();  // row-major, as the original
  if (allowed.defined()) yx = yx.index({allowed.index({yx.select(1, 0), yx.select(1, 1)})});

  const torch::Tensor xy = yx.flip(1).to(torch::kFloat32);
  const torch::Tensor extent =
      torch::tensor({static_cast<float>(width - 1), static_cast<float>(height - 1)}, xy.options());
  const torch::Tensor grid = xy.div(extent).mul_(2).sub_(1).view({1, -1, 1, 2});
  torch::Tensor scores =
      sample(probability, grid, kNearest).mul_(sample(raw.heatmap, grid, kBilinear)).view({-1});
  // (0, 0) marks the padding of the original's batched keypoint list, which it scores -1.
  scores.masked_fill_(yx.eq(0).all(1), -1.f);

  const torch::Tensor positive = scores.gt(0).nonzero().view({-1});
  const auto [top_scores, top] =
      scores.index_select(0, positive).topk(std::min<int64_t>(options.top_k, positive.size(0)));
  const torch::Tensor kept = positive.index_select(0, top);

  const torch::Tensor feats = torch::nn::functional::normalize(
      raw.feats, torch::nn::functional::NormalizeFuncOptions().dim(1));
  const torch::Tensor descriptors = sample(feats, grid.index_select(1, kept), kBicubic).t();
  return {xy.index_select(0, kept), top_scores,
          torch::nn::functional::normalize(descriptors,
                                           torch::nn::functional::NormalizeFuncOptions().dim(1))};
}

}  // namespace matchloc::deep::xfeat
