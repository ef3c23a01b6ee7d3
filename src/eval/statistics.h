#pragma once

#include <cstddef>
#include <vector>

namespace matchloc::eval {

// evo's statistics of an error vector; std is the population standard deviation (divides by n)
// and the median of an even count is the mean of the two middle values.
struct ErrorStats {
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
  std::size_t count = 0;
};

// Throws std::invalid_argument for an empty vector (callers report "no errors" themselves).
ErrorStats compute_statistics(const std::vector<double>& errors);

}  // namespace matchloc::eval
