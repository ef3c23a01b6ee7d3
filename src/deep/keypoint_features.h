// Internal to deep/ (LibTorch): what the learned sparse matchers (XFeat, ALIKED) keep per frame,
// and their matching: mutual nearest neighbours by cosine similarity, one GEMM and an arg-max
// over its rows and columns.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "matching/matcher.h"

namespace matchloc::deep {

struct LearnedKeypoints final : FrameFeatures {
  std::vector<cv::Point2f> keypoints;  // pixels of the image given to prepare
  std::vector<float> scores;
  torch::Tensor descriptors;  // [N, D], L2-normalised rows, on the model's device
  std::vector<cv::Point2f> locations() const override { return keypoints; }
};

// Pairs (i, j) where j is i's most similar descriptor and i is j's, and their similarity is at
// least min_similarity (-1: no threshold). Confidence = the cosine similarity, clamped to [0, 1].
std::vector<Match> match_mutual_nearest(const LearnedKeypoints& a, const LearnedKeypoints& b,
                                        float min_similarity);

// Pairs of indices (i, j) of the same rule, for tests against the original implementations.
std::vector<std::pair<int64_t, int64_t>> mutual_nearest_indices(
    const torch::Tensor& a, const torch::Tensor& b, float min_similarity,
    std::vector<float>* similarity = nullptr);

}  // namespace matchloc::deep
