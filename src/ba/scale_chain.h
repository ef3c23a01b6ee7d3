// ba: the metric lengths of a run of consecutive pairs from everything measured about them. The
// ground plane gives some pairs an absolute length, noisy and with outliers (a wrong plane is off
// by tens of percent); points shared by consecutive pairs give their length ratios, precisely.
// In logarithms both are linear (x_k = log length_k; ground: x_k = log g_k; carried: x_k -
// x_{k-1} = log r_k), so the lengths are a robust (Cauchy) least squares over the chain.
#pragma once

#include <optional>
#include <vector>

namespace matchloc {

struct ChainMeasurement {
  double value = 0;  // a length in metres, or a ratio
  double sigma = 0;  // relative standard deviation
};

// What is known about one pair of the chain.
struct ChainPair {
  std::optional<ChainMeasurement> absolute;  // its length: ground plane, or an earlier estimate
  std::optional<ChainMeasurement> ratio;     // its length over the previous pair's
};

struct ScaleChainOptions {
  double cauchy_sigmas = 2.0;  // the robust loss's scale, in each measurement's sigmas
  int iterations = 10;         // of iteratively reweighted least squares
  void validate() const;
};

// Per pair, its length in metres, or nothing where no absolute measurement reaches it through
// the ratios. Throws InputError for options out of range and std::invalid_argument for a
// measurement that is not positive or has no positive sigma.
std::vector<std::optional<double>> solve_scale_chain(const std::vector<ChainPair>& pairs,
                                                     const ScaleChainOptions& options = {});

}  // namespace matchloc
