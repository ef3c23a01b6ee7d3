#include "deep/keypoint_features.h"

#include <algorithm>
#include <limits>

namespace matchloc::deep {

namespace {

// Row arg-max and column maximum of the similarities, a block of rows at a time. A whole
// 4096 x 4096 matrix is 64 MB of fresh memory per pair (page-faulted in anew, as it is above
// glibc's largest mmap threshold) and its column arg-max a strided reduction: together ten times
// the GEMM. A block of rows stays in cache and its buffer is reused.
void best_in_rows_and_columns(const torch::Tensor& a, const torch::Tensor& b,
                              std::vector<int64_t>& row_best, std::vector<float>& row_value,
                              std::vector<float>& column_value) {
  constexpr int64_t kBlockRows = 256;
  constexpr int kLanes = 16;  // independent maxima, so that the compiler vectorises the loop
  const int64_t na = a.size(0), nb = b.size(0);
  row_best.resize(na);
  row_value.resize(na);
  column_value.assign(nb, -std::numeric_limits<float>::infinity());
  torch::Tensor buffer = torch::empty({std::min(kBlockRows, na), nb}, a.options());
  const torch::Tensor bt = b.t();
  for (int64_t start = 0; start < na; start += kBlockRows) {
    torch::Tensor block = buffer.narrow(0, 0, std::min(kBlockRows, na - start));
    torch::mm_out(block, a.narrow(0, start, block.size(0)), bt);
    const float* row = block.data_ptr<float>();
    float* column = column_value.data();
    for (int64_t i = start; i < start + block.size(0); ++i, row += nb) {
      float lane[kLanes];
      std::fill(lane, lane + kLanes, row[0]);
      int64_t j = 0;
      for (; j + kLanes <= nb; j += kLanes)
        for (int k = 0; k < kLanes; ++k) {
          lane[k] = std::max(lane[k], row[j + k]);
          column[j + k] = std::max(column[j + k], row[j + k]);
        }
      for (; j < nb; ++j) {
        lane[0] = std::max(lane[0], row[j]);
        column[j] = std::max(column[j], row[j]);
      }
      row_value[i] = *std::max_element(lane, lane + kLanes);
      row_best[i] = std::find(row, row + nb, row_value[i]) - row;
    }
  }
}

}  // namespace

std::vector<std::pair<int64_t, int64_t>> mutual_nearest_indices(const torch::Tensor& a,
                                                                const torch::Tensor& b,
                                                                float min_similarity,
                                                                std::vector<float>* similarity) {
  std::vector<std::pair<int64_t, int64_t>> pairs;
  if (similarity) similarity->clear();
  if (a.size(0) == 0 || b.size(0) == 0) return pairs;
  std::vector<int64_t> forward;
  std::vector<float> row_best, column_best;
  if (a.is_cpu()) {
    best_in_rows_and_columns(a.contiguous(), b, forward, row_best, column_best);
  } else {
    const torch::Tensor s = torch::mm(a, b.t());
    const auto [rows, of_a] = s.max(1);
    const torch::Tensor columns = s.amax(0).cpu().contiguous();
    const torch::Tensor values = rows.cpu().contiguous(), indices = of_a.cpu().contiguous();
    forward.assign(indices.data_ptr<int64_t>(), indices.data_ptr<int64_t>() + indices.numel());
    row_best.assign(values.data_ptr<float>(), values.data_ptr<float>() + values.numel());
    column_best.assign(columns.data_ptr<float>(), columns.data_ptr<float>() + columns.numel());
  }
  // i and j = forward[i] are mutual when S[i, j] is also the maximum of column j; a column whose
  // maximum several rows share goes to the first of them, as an arg-max would.
  std::vector<bool> taken(static_cast<std::size_t>(b.size(0)), false);
  for (int64_t i = 0; i < a.size(0); ++i) {
    const int64_t j = forward[i];
    if (row_best[i] != column_best[j] || taken[j] || row_best[i] < min_similarity) continue;
    taken[j] = true;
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
                       std::clamp(similarity[k], 0.f, 1.f), static_cast<int>(pairs[k].first),
                       static_cast<int>(pairs[k].second)});
  return matches;
}

}  // namespace matchloc::deep
