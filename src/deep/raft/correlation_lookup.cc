#include "deep/raft/correlation_lookup.h"

#include <ATen/Parallel.h>

#include <cmath>
#include <stdexcept>

namespace matchloc::deep::raft {
namespace {

constexpr int kMaxCorners = 16;  // radius up to 7

// a . b over n floats (a multiple of 16), in 16 independent sums that the compiler vectorises.
[[gnu::always_inline]] inline float dot(const float* a, const float* b, int64_t n) {
  constexpr int kLanes = 16;
  float sums[kLanes] = {};
  for (int64_t k = 0; k < n; k += kLanes)
    for (int lane = 0; lane < kLanes; ++lane) sums[lane] += a[k + lane] * b[k + lane];
  float total = 0.f;
  for (const float sum : sums) total += sum;
  return total;
}

struct Lookup {
  const CorrelationQueries& a;
  const std::vector<CorrelationLevel>& b;
  int radius;
  const float* xy;
  float* out;
};

// Cells [begin, end) of the lookup; inlined into one copy per instruction set.
[[gnu::always_inline]] inline void lookup_cells(const Lookup& job, int64_t begin, int64_t end) {
  const CorrelationQueries& a = job.a;
  const int radius = job.radius, window = 2 * radius + 1, corners_per_row = window + 1;
  const float scale_down = std::sqrt(static_cast<float>(a.dim));
  const float* x = job.xy;
  const float* y = job.xy + a.cells;
  float corners[kMaxCorners][kMaxCorners];  // [row][column]: correlations at the corners
  for (std::size_t level = 0; level < job.b.size(); ++level) {
    const CorrelationLevel& map = job.b[level];
    const float scale = 1.f / static_cast<float>(1 << level);
    float* const level_out = job.out + static_cast<int64_t>(level) * window * window * a.cells;
    for (int64_t cell = begin; cell < end; ++cell) {
      float* channel = level_out + cell;
      const float cx = x[cell] * scale, cy = y[cell] * scale;
      // Far outside (or not finite): every sample is zero padding.
      if (!(std::abs(cx) < 1e6f && std::abs(cy) < 1e6f)) {
        for (int tap = 0; tap < window * window; ++tap) channel[tap * a.cells] = 0.f;
        continue;
      }
      const float fx = std::floor(cx), fy = std::floor(cy);
      const float tx = cx - fx, ty = cy - fy;
      const int64_t left = static_cast<int64_t>(fx) - radius;
      const int64_t top = static_cast<int64_t>(fy) - radius;
      const float* query = a.features + cell * a.dim;
      for (int row = 0; row < corners_per_row; ++row) {
        const int64_t my = top + row;
        for (int column = 0; column < corners_per_row; ++column) {
          const int64_t mx = left + column;
          const bool inside = my >= 0 && my < map.height && mx >= 0 && mx < map.width;
          corners[row][column] =
              inside ? dot(query, map.features + (my * map.width + mx) * a.dim, a.dim) / scale_down
                     : 0.f;
        }
      }
      // grid_sample's weights and order of the four terms.
      const float nw = (1 - tx) * (1 - ty), ne = tx * (1 - ty), sw = (1 - tx) * ty, se = tx * ty;
      for (int i = 0; i < window; ++i)    // x offset d[i]
        for (int j = 0; j < window; ++j)  // y offset d[j]
          channel[(i * window + j) * a.cells] = corners[j][i] * nw + corners[j][i + 1] * ne +
                                                corners[j + 1][i] * sw + corners[j + 1][i + 1] * se;
    }
  }
}

// The dot products are most of the work: with AVX2 and FMA where the CPU has them (chosen at run
// time, as the build targets any x86-64), else what the build targets.
#if defined(__x86_64__) && defined(__GNUC__)
[[gnu::target("avx2,fma")]] void lookup_cells_avx2(const Lookup& job, int64_t begin, int64_t end) {
  lookup_cells(job, begin, end);
}
#endif

void lookup_cells_default(const Lookup& job, int64_t begin, int64_t end) {
  lookup_cells(job, begin, end);
}

using LookupCells = void (*)(const Lookup&, int64_t, int64_t);

LookupCells best_lookup_cells() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return lookup_cells_avx2;
#endif
  return lookup_cells_default;
}

}  // namespace

void lookup_correlation(const CorrelationQueries& a, const std::vector<CorrelationLevel>& b,
                        int radius, const float* xy, float* out) {
  if (a.dim % 16 != 0 || 2 * radius + 2 > kMaxCorners)
    throw std::invalid_argument("raft: correlation features of an unsupported size");
  static const LookupCells cells = best_lookup_cells();
  const Lookup job{a, b, radius, xy, out};
  at::parallel_for(0, a.cells, 16, [&](int64_t begin, int64_t end) { cells(job, begin, end); });
}

}  // namespace matchloc::deep::raft
