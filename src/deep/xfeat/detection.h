// Internal to deep/xfeat (LibTorch): the original's post-processing (XFeat.detectAndCompute
// after the network): keypoints from the 8x8-cell logits, their reliability-weighted scores,
// the top k, and bicubic descriptors. Shared by both backbones.
#pragma once

#include <torch/torch.h>

#include "deep/xfeat/backbone.h"

namespace matchloc::deep::xfeat {

struct DetectionOptions {
  int64_t top_k = 4096;
  double threshold = 0.05;  // on the keypoint probability of a pixel
};

struct Detections {
  torch::Tensor keypoints;    // [N, 2] float (x, y), integer pixels of the network input
  torch::Tensor scores;       // [N], descending, all > 0
  torch::Tensor descriptors;  // [N, 64], L2-normalised rows
};

// raw: a backbone's outputs for a [1, 1, H, W] image. allowed: bool [H, W] (false where no
// keypoint may be), or undefined for everywhere. The mask is applied before the top k, so
// that masked areas do not take places of the k.
Detections detect_and_compute(const RawOutputs& raw, const DetectionOptions& options,
                              const torch::Tensor& allowed = {});

}  // namespace matchloc::deep::xfeat
