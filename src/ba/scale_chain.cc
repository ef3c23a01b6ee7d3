#include "ba/scale_chain.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/error.h"

namespace matchloc {
namespace {

void check(const std::optional<ChainMeasurement>& m) {
  if (m && !(m->value > 0 && std::isfinite(m->value) && m->sigma > 0 && std::isfinite(m->sigma)))
    throw std::invalid_argument("solve_scale_chain: a measurement must be positive with sigma > 0");
}

double cauchy_weight(double residual, double sigma, double sigmas) {
  const double u = residual / (sigmas * sigma);
  return 1.0 / (1.0 + u * u);
}

// Pairs [first, end) linked by ratios, with at least one absolute measurement: x_k = c + o_k
// with o_k the summed log ratios; c starts at the median of the absolutes' offsets, then IRLS
// on the tridiagonal normal equations (Thomas algorithm).
void solve_segment(const std::vector<ChainPair>& pairs, std::size_t first, std::size_t end,
                   const ScaleChainOptions& options, std::vector<std::optional<double>>& out) {
  const std::size_t n = end - first;
  std::vector<double> x(n, 0.0), offsets;
  for (std::size_t k = 1; k < n; ++k) x[k] = x[k - 1] + std::log(pairs[first + k].ratio->value);
  for (std::size_t k = 0; k < n; ++k)
    if (const auto& a = pairs[first + k].absolute) offsets.push_back(std::log(a->value) - x[k]);
  if (offsets.empty()) return;
  auto mid = offsets.begin() + static_cast<std::ptrdiff_t>(offsets.size() / 2);
  std::nth_element(offsets.begin(), mid, offsets.end());
  for (double& v : x) v += *mid;

  std::vector<double> diag(n), upper(n), rhs(n);
  for (int it = 0; it < options.iterations; ++it) {
    std::fill(diag.begin(), diag.end(), 0.0);
    std::fill(upper.begin(), upper.end(), 0.0);
    std::fill(rhs.begin(), rhs.end(), 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      const ChainPair& p = pairs[first + k];
      if (p.absolute) {
        const double z = std::log(p.absolute->value), s = p.absolute->sigma;
        const double w = cauchy_weight(x[k] - z, s, options.cauchy_sigmas) / (s * s);
        diag[k] += w;
        rhs[k] += w * z;
      }
      if (k > 0) {  // x_k - x_{k-1} = log ratio
        const double z = std::log(p.ratio->value), s = p.ratio->sigma;
        const double w = cauchy_weight(x[k] - x[k - 1] - z, s, options.cauchy_sigmas) / (s * s);
        diag[k] += w;
        diag[k - 1] += w;
        upper[k - 1] -= w;
        rhs[k] += w * z;
        rhs[k - 1] -= w * z;
      }
    }
    // Forward elimination and back substitution of the symmetric tridiagonal system.
    std::vector<double> c(n), d(n);
    c[0] = upper[0] / diag[0];
    d[0] = rhs[0] / diag[0];
    for (std::size_t k = 1; k < n; ++k) {
      const double m = diag[k] - upper[k - 1] * c[k - 1];
      c[k] = upper[k] / m;
      d[k] = (rhs[k] - upper[k - 1] * d[k - 1]) / m;
    }
    x[n - 1] = d[n - 1];
    for (std::size_t k = n - 1; k-- > 0;) x[k] = d[k] - c[k] * x[k + 1];
  }
  for (std::size_t k = 0; k < n; ++k) out[first + k] = std::exp(x[k]);
}

}  // namespace

void ScaleChainOptions::validate() const {
  if (!(cauchy_sigmas > 0)) throw InputError("scale_chain.cauchy_sigmas", "must be positive");
  if (iterations < 1) throw InputError("scale_chain.iterations", "must be at least 1");
}

std::vector<std::optional<double>> solve_scale_chain(const std::vector<ChainPair>& pairs,
                                                     const ScaleChainOptions& options) {
  options.validate();
  for (const ChainPair& p : pairs) {
    check(p.absolute);
    check(p.ratio);
  }
  std::vector<std::optional<double>> out(pairs.size());
  std::size_t first = 0;
  for (std::size_t k = 1; k <= pairs.size(); ++k) {
    if (k == pairs.size() || !pairs[k].ratio) {
      solve_segment(pairs, first, k, options, out);
      first = k;
    }
  }
  return out;
}

}  // namespace matchloc
