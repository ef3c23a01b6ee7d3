// Internal to deep/raft: the correlation lookup of CorrelationPyramid on the CPU, on plain float
// arrays. Each cell's correlations are computed where they are sampled: a level's 49 window
// offsets are whole cells, so one 8x8 grid of bilinear corners (64 dot products) and one set of
// bilinear weights serve them all. Compiled optimised in every build type (tests run it).
#pragma once

#include <cstdint>
#include <vector>

namespace matchloc::deep::raft {

struct CorrelationQueries {
  const float* features;       // [cells, dim], row-major cells of a's 1/8 grid
  int64_t cells = 0, dim = 0;  // dim: a multiple of 16
};

struct CorrelationLevel {
  const float* features;  // [height * width, dim]: b's features pooled to this level
  int64_t height = 0, width = 0;
};

// For every cell c of a at (x[c], y[c]) (xy: x for all cells, then y; pixels of level 0 of b)
// and every level l: the correlation a_c . b_l / sqrt(dim) sampled bilinearly (zero outside
// the map, grid_sample's align_corners=True arithmetic) at (x / 2^l + d[i], y / 2^l + d[j]),
// d = -radius..radius, into channel l*(2r+1)^2 + i*(2r+1) + j of out ([channels, cells]).
void lookup_correlation(const CorrelationQueries& a, const std::vector<CorrelationLevel>& b,
                        int radius, const float* xy, float* out);

}  // namespace matchloc::deep::raft
