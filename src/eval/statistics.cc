#include "eval/statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace matchloc::eval {

ErrorStats compute_statistics(const std::vector<double>& errors) {
  if (errors.empty()) throw std::invalid_argument("compute_statistics: no errors");
  const double n = static_cast<double>(errors.size());
  ErrorStats stats;
  stats.count = errors.size();
  double sum = 0;
  for (double e : errors) {
    sum += e;
    stats.sse += e * e;
  }
  stats.mean = sum / n;
  stats.rmse = std::sqrt(stats.sse / n);
  double squared_deviations = 0;
  for (double e : errors) squared_deviations += (e - stats.mean) * (e - stats.mean);
  stats.std = std::sqrt(squared_deviations / n);

  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t half = sorted.size() / 2;
  stats.median = sorted.size() % 2 ? sorted[half] : (sorted[half - 1] + sorted[half]) / 2;
  stats.min = sorted.front();
  stats.max = sorted.back();
  return stats;
}

}  // namespace matchloc::eval
