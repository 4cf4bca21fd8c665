#include "lincov/sampling/statistics.h"

#include <fmt/format.h>

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <stdexcept>
#include <tuple>

namespace lincov {

std::pair<double, double> MeanSquareInterval(double mean_square, double mean_square_se,
                                             double confidence) {
  const double z =
      boost::math::quantile(boost::math::normal_distribution<double>(), 0.5 + 0.5 * confidence);
  const double lo = std::max(0.0, mean_square - z * mean_square_se);
  const double hi = mean_square + z * mean_square_se;
  return {std::sqrt(lo), std::sqrt(hi)};
}

std::pair<double, double> RmsChiSquareInterval(double mean_square, double nu, double confidence) {
  if (!(nu > 0.0) || !(confidence > 0.0 && confidence < 1.0) || mean_square < 0.0) {
    throw std::invalid_argument(fmt::format(
        "RmsChiSquareInterval: need nu > 0, 0 < confidence < 1, mean square >= 0; got nu = {}, "
        "confidence = {}, mean square = {}",
        nu, confidence, mean_square));
  }
  const boost::math::chi_squared_distribution<double> chi2(nu);
  const double alpha = 1.0 - confidence;
  const double q_hi = boost::math::quantile(chi2, 1.0 - 0.5 * alpha);
  const double q_lo = boost::math::quantile(chi2, 0.5 * alpha);
  return {std::sqrt(nu * mean_square / q_hi), std::sqrt(nu * mean_square / q_lo)};
}

RmsStatistic RmsStatistics(const std::vector<double>& d, double confidence) {
  RmsStatistic s;
  s.n = static_cast<int>(d.size());
  if (s.n < 2) return s;
  double sum = 0.0, sum_sq = 0.0;
  for (double v : d) {
    sum += v;
    sum_sq += v * v;
  }
  s.mean = sum / s.n;
  s.mean_square = sum_sq / s.n;
  double spread = 0.0;
  for (double v : d) spread += (v * v - s.mean_square) * (v * v - s.mean_square);
  s.var_square = spread / (s.n - 1);
  s.mean_square_se = std::sqrt(s.var_square) / std::sqrt(static_cast<double>(s.n));
  s.rms = std::sqrt(s.mean_square);
  std::tie(s.ci_lo, s.ci_hi) = MeanSquareInterval(s.mean_square, s.mean_square_se, confidence);
  return s;
}

}  // namespace lincov
