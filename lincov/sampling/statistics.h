#pragma once
// RMS statistics of Monte Carlo samples and their confidence intervals: the one implementation
// every Monte Carlo reports with (issue 13 item 3).
//
// From N per-sample deviations d_i (any unit u) RmsStatistics computes, in index order (two
// passes, so the result does not depend on threads):
//   mean         = sum d_i / N                              (u; a nonlinear bias shows here)
//   mean_square  = sum d_i^2 / N                            (u^2)
//   var_square   = sum (d_i^2 - mean_square)^2 / (N - 1)    (u^4, sample variance of the d_i^2)
//   mean_square_se = sqrt(var_square) / sqrt(N)             (u^2)
//   rms          = sqrt(mean_square)                        (u)
//   [ci_lo, ci_hi] = MeanSquareInterval(mean_square, mean_square_se, confidence)   (u)
//
// Example:
//   const RmsStatistic s = RmsStatistics(deviations_km);
//   fmt::print("{:.1f} km [{:.1f}, {:.1f}]\n", s.rms, s.ci_lo, s.ci_hi);
#include <utility>
#include <vector>

namespace lincov {

/// The confidence of every interval lincov reports (the seeds' "95 %").
inline constexpr double kConfidence95 = 0.95;

/// Interval of an RMS from the squares of N deviations: the normal approximation on the mean of
/// squares, ms +- z s_{d^2}/sqrt(N), z = the (1 + confidence)/2 quantile of N(0, 1) (Boost.Math),
/// with s_{d^2}/sqrt(N) = mean_square_se, the low end clamped at 0, then square roots. Chosen
/// over the chi-square interval on N ms / sigma^2 because that one is exact only for zero-mean
/// Gaussian d_i, while the case where Monte Carlo and linear theory differ is exactly the
/// non-Gaussian one (the seed's nonlinear crossrange); for Gaussian d_i, s_{d^2}^2 -> 2 sigma^4
/// and both intervals agree to O(1/sqrt(N)) (N = 1000: to ~3 % of their width). Returns [lo, hi]
/// of the RMS (units of sqrt(mean_square)). Needs N >= 2.
std::pair<double, double> MeanSquareInterval(double mean_square, double mean_square_se,
                                             double confidence = kConfidence95);

/// Interval of an RMS from nu * ms / sigma^2 ~ chi^2(nu) (exact for zero-mean Gaussian
/// deviations with nu = N; Satterthwaite's effective nu otherwise): [sqrt(nu ms / q_hi),
/// sqrt(nu ms / q_lo)] with q the (1 +- confidence)/2 quantiles of chi^2(nu) (Boost.Math).
/// @throws std::invalid_argument unless nu > 0, 0 < confidence < 1 and mean_square >= 0.
std::pair<double, double> RmsChiSquareInterval(double mean_square, double nu, double confidence);

/// Statistics of one RMS figure from its per-sample values (see the file comment). With N < 2
/// every field but n stays 0 (no interval can be formed).
struct RmsStatistic {
  int n{0};
  double mean{0.0};
  double mean_square{0.0};
  double var_square{0.0};
  double mean_square_se{0.0};
  double rms{0.0};
  double ci_lo{0.0};
  double ci_hi{0.0};
};

/// RMS statistics of the deviations d (see the file comment); confidence as MeanSquareInterval.
RmsStatistic RmsStatistics(const std::vector<double>& d, double confidence = kConfidence95);

}  // namespace lincov
