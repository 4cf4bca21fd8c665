#pragma once
// Checks shared by the reference targetings' tests (tests/transition/lunar_return_reference_test,
// circumlunar_reference_test): the variational Jacobian against central differences of the full
// residuals, and the residuals' integration noise. Both take the targeting's residual map over
// its four unknowns (h, rad, km/s, rad), residuals in km.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>

namespace lincov::testing {

using TargetingPoint = std::array<double, 4>;
/// The first four residuals (km) of a targeting at its unknowns u.
using TargetingResidualMap = std::function<std::array<double, 4>(const TargetingPoint& u)>;

/// Largest column-wise relative difference |J_cd - J| / |J_cd| between `jacobian` (4 x 4,
/// row-major, d r_i / d u_k) and central differences of `residuals` at u with `steps` per unknown.
/// Prints each column's norm and difference under `label`.
inline double JacobianMismatch(const TargetingResidualMap& residuals,
                               const std::array<double, 16>& jacobian, const TargetingPoint& u,
                               const TargetingPoint& steps, const char* label) {
  double worst = 0.0;
  for (int k = 0; k < 4; ++k) {
    TargetingPoint up = u, um = u;
    up[k] += steps[k];
    um[k] -= steps[k];
    const std::array<double, 4> rp = residuals(up);
    const std::array<double, 4> rm = residuals(um);
    double diff = 0.0, norm = 0.0;
    for (int i = 0; i < 4; ++i) {
      const double cd = (rp[i] - rm[i]) / (2.0 * steps[k]);
      diff += std::pow(cd - jacobian[i * 4 + k], 2);
      norm += cd * cd;
    }
    std::printf("%s column %d: |J| %.6e, relative difference %.3e\n", label, k, std::sqrt(norm),
                std::sqrt(diff / norm));
    worst = std::max(worst, std::sqrt(diff / norm));
  }
  return worst;
}

/// The residuals' noise (km rms per residual): `residuals` at the 2 half + 1 points u + k d,
/// k = -half .. half, minus their linear part r(u) + k J d (J: `jacobian` as above). With d far
/// inside the linear range, what is left is the integration's step-sequence noise.
inline std::array<double, 4> ResidualNoise(const TargetingResidualMap& residuals,
                                           const std::array<double, 16>& jacobian,
                                           const TargetingPoint& u, const TargetingPoint& d,
                                           int half) {
  const std::array<double, 4> r0 = residuals(u);
  std::array<double, 4> sum2{};
  for (int k = -half; k <= half; ++k) {
    TargetingPoint v = u;
    for (int j = 0; j < 4; ++j) v[j] += k * d[j];
    const std::array<double, 4> r = residuals(v);
    for (int i = 0; i < 4; ++i) {
      double linear = r0[i];
      for (int j = 0; j < 4; ++j) linear += jacobian[i * 4 + j] * k * d[j];
      sum2[i] += std::pow(r[i] - linear, 2);
    }
  }
  std::array<double, 4> rms{};
  for (int i = 0; i < 4; ++i) rms[i] = std::sqrt(sum2[i] / (2 * half + 1));
  return rms;
}

}  // namespace lincov::testing
