#include "ba/scale_chain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "core/error.h"

namespace matchloc {
namespace {

// Lengths of a vehicle speeding up and slowing down, ratios exact to 1 %, ground planes
// measured with 10 % noise on every other pair and one of them a wrong plane (+150 %).
TEST(ScaleChain, RatiosCarryTheGroundPlanesAndOutvoteAWrongPlane) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 1);
  std::vector<double> truth;
  for (int k = 0; k < 12; ++k) truth.push_back(4.0 + 3.0 * std::sin(0.4 * k));
  std::vector<ChainPair> chain(truth.size());
  for (std::size_t k = 0; k < truth.size(); ++k) {
    if (k % 2 == 0)
      chain[k].absolute = ChainMeasurement{truth[k] * std::exp(0.1 * noise(rng)), 0.1};
    if (k > 0)
      chain[k].ratio =
          ChainMeasurement{truth[k] / truth[k - 1] * std::exp(0.01 * noise(rng)), 0.01};
  }
  chain[4].absolute = ChainMeasurement{truth[4] * 2.5, 0.1};
  const std::vector<std::optional<double>> lengths = solve_scale_chain(chain);
  ASSERT_EQ(lengths.size(), truth.size());
  double worst = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    ASSERT_TRUE(lengths[k]);
    worst = std::max(worst, std::abs(*lengths[k] / truth[k] - 1));
  }
  EXPECT_LT(worst, 0.08);  // six noisy planes averaged, the wrong one all but ignored
}

TEST(ScaleChain, ASegmentWithoutAnAbsoluteStaysUnknown) {
  std::vector<ChainPair> chain(5);
  chain[0].absolute = ChainMeasurement{6.0, 0.1};
  chain[1].ratio = ChainMeasurement{0.5, 0.01};
  // chain[2] has no ratio: a new segment, with nothing absolute in it
  chain[3].ratio = ChainMeasurement{2.0, 0.01};
  chain[4].ratio = ChainMeasurement{2.0, 0.01};
  const auto lengths = solve_scale_chain(chain);
  ASSERT_TRUE(lengths[0] && lengths[1]);
  EXPECT_NEAR(*lengths[1], 3.0, 1e-9);
  EXPECT_FALSE(lengths[2] || lengths[3] || lengths[4]);
  chain[4].absolute = ChainMeasurement{8.0, 0.1};  // now reached backwards through the ratios
  const auto again = solve_scale_chain(chain);
  ASSERT_TRUE(again[2]);
  EXPECT_NEAR(*again[2], 2.0, 1e-6);
}

TEST(ScaleChain, RejectsBadMeasurementsAndOptions) {
  std::vector<ChainPair> chain(1);
  chain[0].absolute = ChainMeasurement{-1.0, 0.1};
  EXPECT_THROW(solve_scale_chain(chain), std::invalid_argument);
  chain[0].absolute = ChainMeasurement{1.0, 0.0};
  EXPECT_THROW(solve_scale_chain(chain), std::invalid_argument);
  ScaleChainOptions bad;
  bad.iterations = 0;
  chain[0].absolute = ChainMeasurement{1.0, 0.1};
  EXPECT_THROW(solve_scale_chain(chain, bad), InputError);
  EXPECT_TRUE(solve_scale_chain({}).empty());
}

}  // namespace
}  // namespace matchloc
