// core: the median of a sample (the upper one of an even count), for the robust estimates of
// the scale and the mount.
#pragma once

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace matchloc {

// Takes its copy to partially sort. std::invalid_argument for an empty sample.
inline double median_of(std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("median_of: no values");
  auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace matchloc
