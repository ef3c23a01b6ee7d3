#include "matching/descriptor_matching.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace matchloc {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Rows of a whose distances to all of b are computed together: a few MB of distances.
constexpr int kBlockRows = 256;

// For every row of a: its nearest and second-nearest row of b; for every row of b: its nearest
// row of a. Distances in the units of the distance function (squared for L2).
struct Neighbours {
  std::vector<int> forward;
  std::vector<float> d1, d2;
  std::vector<int> backward;
};

struct ColumnBest {
  std::vector<float> distance;
  std::vector<int> row;
};

// Updates the neighbours of the rows [first, first + distances.rows) and the columns' nearest
// rows from a block of distances (CV_32F, one row per row of a, one column per row of b).
void scan_block(const cv::Mat& distances, int first, Neighbours& n, ColumnBest& columns) {
  for (int r = 0; r < distances.rows; ++r) {
    const float* d = distances.ptr<float>(r);
    float best = kInf, second = kInf;
    int best_j = -1;
    for (int j = 0; j < distances.cols; ++j) {
      if (d[j] < best) {
        second = best;
        best = d[j];
        best_j = j;
      } else if (d[j] < second) {
        second = d[j];
      }
      if (d[j] < columns.distance[j]) {
        columns.distance[j] = d[j];
        columns.row[j] = first + r;
      }
    }
    n.forward[first + r] = best_j;
    n.d1[first + r] = best;
    n.d2[first + r] = second;
  }
}

// Runs block_distances(first, last, out) over all blocks of rows of a and gathers the
// neighbours; blocks run in parallel (OpenCV's threads) when `parallel`.
template <typename BlockDistances>
Neighbours nearest_neighbours(int rows_a, int rows_b, BlockDistances block_distances,
                              bool parallel) {
  Neighbours n;
  n.forward.assign(rows_a, -1);
  n.d1.assign(rows_a, kInf);
  n.d2.assign(rows_a, kInf);
  const int blocks = (rows_a + kBlockRows - 1) / kBlockRows;
  std::vector<ColumnBest> partial(blocks);
  const auto run = [&](const cv::Range& range) {
    cv::Mat distances;
    for (int block = range.start; block < range.end; ++block) {
      const int first = block * kBlockRows, last = std::min(rows_a, first + kBlockRows);
      partial[block] = {std::vector<float>(rows_b, kInf), std::vector<int>(rows_b, -1)};
      block_distances(first, last, distances);
      scan_block(distances, first, n, partial[block]);
    }
  };
  if (parallel)
    cv::parallel_for_(cv::Range(0, blocks), run);
  else
    run(cv::Range(0, blocks));

  // Earlier blocks win ties, as a sequential scan would.
  n.backward.assign(rows_b, -1);
  std::vector<float> backward_d(rows_b, kInf);
  for (const ColumnBest& columns : partial) {
    for (int j = 0; j < rows_b; ++j) {
      if (columns.distance[j] < backward_d[j]) {
        backward_d[j] = columns.distance[j];
        n.backward[j] = columns.row[j];
      }
    }
  }
  return n;
}

// Squared L2 distances from |x - y|^2 = |x|^2 + |y|^2 - 2 x.y, the dot products of a block from
// one GEMM (several times faster than brute-force k-NN; BLAS brings its own threads).
Neighbours l2_neighbours(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat a_norms, b_norms;
  cv::reduce(a.mul(a), a_norms, 1, cv::REDUCE_SUM);
  cv::reduce(b.mul(b), b_norms, 1, cv::REDUCE_SUM);
  const cv::Mat b_norm_row = b_norms.t();
  const auto block = [&](int first, int last, cv::Mat& distances) {
    cv::gemm(a.rowRange(first, last), b, -2.0, cv::noArray(), 0.0, distances, cv::GEMM_2_T);
    for (int r = 0; r < last - first; ++r) {
      cv::Mat row = distances.row(r);
      row += b_norm_row;
      row += a_norms.at<float>(first + r);
    }
  };
  Neighbours n = nearest_neighbours(a.rows, b.rows, block, false);
  // Rounding can make a squared distance slightly negative.
  for (float* d : {n.d1.data(), n.d2.data()}) {
    for (int i = 0; i < a.rows; ++i) d[i] = std::sqrt(std::max(d[i], 0.f));
  }
  return n;
}

// Descriptor rows as 64-bit words, zero-padded to a multiple of four words (ORB's 256 bits are
// exactly four) so that the distance loop runs unrolled by four.
constexpr int kWordGroup = 4;

int padded_words(int bytes) {
  const int group_bytes = 8 * kWordGroup;
  return (bytes + group_bytes - 1) / group_bytes * kWordGroup;
}

std::vector<std::uint64_t> packed_words(const cv::Mat& descriptors, int words) {
  std::vector<std::uint64_t> packed(static_cast<std::size_t>(descriptors.rows) * words, 0);
  for (int i = 0; i < descriptors.rows; ++i)
    std::memcpy(&packed[static_cast<std::size_t>(i) * words], descriptors.ptr(i),
                static_cast<std::size_t>(descriptors.cols));
  return packed;
}

// Compiled twice, with and without the POPCNT instruction, and picked at load time: the
// portable build would otherwise count bits in software.
__attribute__((target_clones("popcnt", "default"))) void hamming_block(
    const std::uint64_t* a, int rows_a, const std::uint64_t* b, int rows_b, int words, float* out) {
  for (int i = 0; i < rows_a; ++i) {
    const std::uint64_t* x = a + static_cast<std::ptrdiff_t>(i) * words;
    for (int j = 0; j < rows_b; ++j) {
      const std::uint64_t* y = b + static_cast<std::ptrdiff_t>(j) * words;
      int bits = 0;
      for (int w = 0; w < words; w += kWordGroup) {
        bits += __builtin_popcountll(x[w] ^ y[w]) + __builtin_popcountll(x[w + 1] ^ y[w + 1]) +
                __builtin_popcountll(x[w + 2] ^ y[w + 2]) +
                __builtin_popcountll(x[w + 3] ^ y[w + 3]);
      }
      out[static_cast<std::ptrdiff_t>(i) * rows_b + j] = static_cast<float>(bits);
    }
  }
}

Neighbours hamming_neighbours(const cv::Mat& a, const cv::Mat& b) {
  const int words = padded_words(a.cols);
  const std::vector<std::uint64_t> pa = packed_words(a, words), pb = packed_words(b, words);
  const auto block = [&](int first, int last, cv::Mat& distances) {
    distances.create(last - first, b.rows, CV_32F);
    hamming_block(&pa[static_cast<std::size_t>(first) * words], last - first, pb.data(), b.rows,
                  words, distances.ptr<float>());
  };
  return nearest_neighbours(a.rows, b.rows, block, true);
}

}  // namespace

std::vector<DescriptorMatch> match_descriptors(const cv::Mat& a, const cv::Mat& b,
                                               const DescriptorMatchOptions& options) {
  // The ratio test needs a second neighbour (and a detector gives an untyped empty matrix for
  // an image without features).
  if (a.empty() || b.rows < 2) return {};
  if (a.type() != b.type() || a.cols != b.cols || (a.type() != CV_32F && a.type() != CV_8U))
    throw std::invalid_argument(
        "match_descriptors: descriptors must be both CV_32F or both CV_8U, of equal width");

  const Neighbours n = a.type() == CV_32F ? l2_neighbours(a, b) : hamming_neighbours(a, b);
  std::vector<DescriptorMatch> matches;
  for (int i = 0; i < a.rows; ++i) {
    const int j = n.forward[i];
    if (j < 0 || !(n.d1[i] < options.ratio * n.d2[i])) continue;
    if (options.mutual && n.backward[j] != i) continue;
    matches.push_back({i, j, 1.f - 0.5f * n.d1[i] / (n.d2[i] * options.ratio)});
  }
  return matches;
}

}  // namespace matchloc
