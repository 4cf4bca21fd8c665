#include "lincov/engine/linear_monte_carlo.h"

#include <cmath>

#include "lincov/sampling/covariance_root.h"
#include "lincov/sampling/sample_stream.h"
#include "lincov/sampling/statistics.h"
#include "models/mechanization.h"

namespace lincov {
namespace {

/// Distinguishes this Monte Carlo's streams from other Monte Carlos run with the same seed
/// (ASCII "LNMC").
constexpr std::uint32_t kStreamTag = 0x4c4e4d43u;

template <int N>
Eigen::Matrix<double, N, 1> Gaussian(SampleStream& rng) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = rng.Normal();
  return v;
}

}  // namespace

double LinearMonteCarloResult::Rms(std::size_t n) const { return std::sqrt(mean_square.at(n)); }

double LinearMonteCarloResult::RmsStandardError(std::size_t n) const {
  return mean_square_se.at(n) / (2.0 * Rms(n));
}

LinearMonteCarloResult RunLinearMonteCarlo(const EngineSetup& setup, const EngineResult& run,
                                           int samples, std::uint64_t seed) {
  const transition::StmTable& table = *setup.table;
  const Matrix6d l0 = CovarianceFactor<6>(setup.W0, "W0 of the linear Monte Carlo");
  const Matrix3d lm = CovarianceFactor<3>(setup.S_M, "S_M of the linear Monte Carlo");
  std::vector<Eigen::Matrix3d> lq;
  for (const auto& m : setup.measurements) {
    lq.push_back(CovarianceFactor<3>(m.Q, "Q of the linear Monte Carlo"));
  }
  // Phi between consecutive events, computed once.
  std::vector<Matrix6d> phis;
  double t = setup.t_start;
  for (const Event& e : setup.events) {
    phis.push_back(table.Phi(e.t, t));
    t = e.t;
  }
  const std::size_t n_corr = run.corrections.size();
  // Per correction, |v_a| of every sample (km/s), in sample order.
  std::vector<std::vector<double>> magnitude(n_corr);
  for (int i = 0; i < samples; ++i) {
    SampleStream rng(seed, static_cast<std::uint64_t>(i), kStreamTag);
    Vector6d x = l0 * Gaussian<6>(rng);
    Vector6d xh = Vector6d::Zero();
    std::size_t c = 0;
    for (std::size_t k = 0; k < setup.events.size(); ++k) {
      const Event& e = setup.events[k];
      x = phis[k] * x;
      xh = phis[k] * xh;
      if (e.kind == EventKind::kObservation) {
        const auto& m = setup.measurements[e.number - 1];
        const Vector3d z = m.H * x + lq[e.number - 1] * Gaussian<3>(rng);
        xh += run.kalman_gains[e.number - 1] * (z - m.H * xh);
        continue;
      }
      const CorrectionRecord& rec = run.corrections[c];
      const Vector3d v_d = rec.G * xh;
      const Vector3d v_a = setup.mechanization_errors
                               ? models::ExecutedCorrection(v_d, setup.mechanization, rng.Engine())
                               : v_d;
      x.tail<3>() += v_a;
      xh.tail<3>() += v_a + lm * Gaussian<3>(rng);
      magnitude[c].push_back(v_a.norm());
      ++c;
    }
  }
  LinearMonteCarloResult out;
  out.samples = samples;
  for (std::size_t c = 0; c < n_corr; ++c) {
    const RmsStatistic r = RmsStatistics(magnitude[c]);
    out.mean_square.push_back(r.mean_square);
    out.mean_square_se.push_back(r.mean_square_se);
  }
  return out;
}

}  // namespace lincov
