#pragma once
// A Monte Carlo of the *linear* system the engine describes (issue 3 acceptance): the same STMs,
// the same Kalman gains and guidance matrices, but sampled deviations instead of covariances:
//   x0 ~ N(0, W0), x_hat0 = 0 (so e0 = x0 and P0 = W0)
//   between events     x <- Phi x,  x_hat <- Phi x_hat
//   observation        z = H x + nu, nu ~ N(0, Q);  x_hat <- x_hat + K (z - H x_hat)
//   correction         v_d = G x_hat; v_a drawn from App. B's actual error model
//                      (pointing angle, plane angle, cut-off, proportional: not Gaussian S);
//                      x <- x + B v_a;  x_hat <- x_hat + B (v_a + mu), mu ~ N(0, S_M)
// It shares no covariance algebra with the engine (no W, P, S), so the RMS of |v_a| over the
// samples is an independent check of (C1)-(C5), (C14) and of the S model.
#include <cstdint>
#include <vector>

#include "lincov/engine/engine.h"

namespace lincov {

struct LinearMonteCarloResult {
  /// Per correction: mean of |v_a|^2 (km^2/s^2) and its standard error.
  std::vector<double> mean_square;
  std::vector<double> mean_square_se;
  int samples{0};
  /// RMS and its standard error (delta method: se(rms) = se(ms) / (2 rms)), km/s.
  double Rms(std::size_t n) const;
  double RmsStandardError(std::size_t n) const;
};

/// Runs `samples` samples of setup's schedule with the gains of `run` (an engine result for the
/// same setup and law). Sample i draws from its own stream seeded by (seed, i).
LinearMonteCarloResult RunLinearMonteCarlo(const EngineSetup& setup, const EngineResult& run,
                                           int samples, std::uint64_t seed);

}  // namespace lincov
