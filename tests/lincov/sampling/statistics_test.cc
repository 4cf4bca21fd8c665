#include "lincov/sampling/statistics.h"

#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <vector>

#include "lincov/sampling/sample_stream.h"

namespace lincov {
namespace {

// RmsStatistics against a hand computation on four values (exact in binary: tolerance 1e-15
// relative is a few roundings).
TEST(RmsStatistics, MatchesHandComputation) {
  const RmsStatistic s = RmsStatistics({1.0, -1.0, 3.0, -3.0});
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 0.0);
  EXPECT_DOUBLE_EQ(s.mean_square, 5.0);              // (1 + 1 + 9 + 9) / 4
  EXPECT_DOUBLE_EQ(s.var_square, 4.0 * 16.0 / 3.0);  // squares 1,1,9,9: deviations +-4
  EXPECT_DOUBLE_EQ(s.mean_square_se, std::sqrt(64.0 / 3.0) / 2.0);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(5.0));
  const auto [lo, hi] = MeanSquareInterval(s.mean_square, s.mean_square_se);
  EXPECT_EQ(s.ci_lo, lo);
  EXPECT_EQ(s.ci_hi, hi);
  EXPECT_EQ(RmsStatistics({2.0}).rms, 0.0);  // N < 2: no statistics
}

// The normal-approximation interval of MeanSquareInterval against the exact chi-square interval
// for Gaussian deviations (Boost.Math quantiles).
TEST(MeanSquareInterval, AgreesWithChiSquareForGaussian) {
  constexpr int kN = 1000;
  const double sigma = 2.0;
  // Gaussian: E[d^2] = sigma^2, sd(d^2) = sqrt(2) sigma^2.
  const double ms = sigma * sigma;
  const double se = std::sqrt(2.0) * sigma * sigma / std::sqrt(double(kN));
  const auto [lo, hi] = MeanSquareInterval(ms, se);
  const auto [chi_lo, chi_hi] = RmsChiSquareInterval(ms, kN, kConfidence95);
  // Both are 95 % intervals for sigma; they differ at O(1/sqrt(N)) of their width (skewness of
  // chi-square): 5 % of the width is that bound for N = 1000 (measured difference ~2.5 %).
  const double width = chi_hi - chi_lo;
  EXPECT_NEAR(lo, chi_lo, 0.05 * width);
  EXPECT_NEAR(hi, chi_hi, 0.05 * width);
  EXPECT_THROW(RmsChiSquareInterval(1.0, 0.0, 0.95), std::invalid_argument);
}

// Coverage: 400 experiments of N = 1000 Gaussian deviations (drawn with SampleStream) with a
// known sigma. The count covering sigma is Binomial(400, p): sd 0.011 in p; the band 0.91 ..
// 0.99 is 3.5 sd below and 3.5 above 0.95, and leaves room for the normal approximation's small
// O(1/sqrt(N)) undercoverage (with N = 200 it measured 0.91). An interval of the wrong width
// (z of 90 % or 99 %, or a missing sqrt(N)) leaves the band.
TEST(RmsStatistics, IntervalCoversTheTrueRms) {
  constexpr int kExperiments = 400, kSamples = 1000;
  constexpr std::uint32_t kTag = 0x57a7u;
  const double sigma = 2.0;
  int covered = 0;
  for (int e = 0; e < kExperiments; ++e) {
    SampleStream rng(99, static_cast<std::uint64_t>(e), kTag);
    std::vector<double> d(kSamples);
    for (double& x : d) x = sigma * rng.Normal();
    const RmsStatistic s = RmsStatistics(d);
    if (s.ci_lo <= sigma && sigma <= s.ci_hi) ++covered;
  }
  const double coverage = double(covered) / kExperiments;
  EXPECT_GT(coverage, 0.91);
  EXPECT_LT(coverage, 0.99);
}

}  // namespace
}  // namespace lincov
