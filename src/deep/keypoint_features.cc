#include "deep/keypoint_features.h"

#include <algorithm>

namespace matchloc::deep {

std::vector<std::pair<int64_t, int64_t>> mutual_nearest_indices(const torch::Tensor& a,
                                                                const torch::Tensor& b,
                                                                float min_similarity,
                                                                std::vector<float>* similarity) {
  std::vector<std::pair<int64_t, int64_t>> pairs;
  if (similarity) similarity->clear();
  if (a.size(0) == 0 || b.size(0) == 0) return pairs;
  const torch::Tensor s = torch::mm(a, b.t());
  const auto [best_in_b, of_a] = s.max(1);
  const torch::Tensor of_b = std::get<1>(s.max(0));
  const torch::Tensor rows = best_in_b.cpu().contiguous();
  const torch::Tensor a_to_b = of_a.cpu().contiguous();
  const torch::Tensor b_to_a = of_b.cpu().contiguous();
  const float* row_best = rows.data_ptr<float>();
  const int64_t* forward = a_to_b.data_ptr<int64_t>();
  const int64_t* backward = b_to_a.data_ptr<int64_t>();
  for (int64_t i = 0; i < a.size(0); ++i) {
    const int64_t j = forward[i];
    if (backward[j] != i || row_best[i] < min_similarity) continue;
    pairs.emplace_back(i, j);
    if (similarity) similarity->push_back(row_best[i]);
  }
  return pairs;
}

std::vector<Match> match_mutual_nearest(const LearnedKeypoints& a, const LearnedKeypoints& b,
                                        float min_similarity) {
  std::vector<float> similarity;
  const auto pairs =
      mutual_nearest_indices(a.descriptors, b.descriptors, min_similarity, &similarity);
  std::vector<Match> matches;
  matches.reserve(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k)
    matches.push_back({a.keypoints[pairs[k].first], b.keypoints[pairs[k].second],
                       std::clamp(similarity[k], 0.f, 1.f)});
  return matches;
}

}  // namespace matchloc::deep
