#include "lincov/engine/linear_monte_carlo.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "models/mechanization.h"

namespace lincov {
namespace {

// A symmetric-PSD square root (eigen-decomposition; tolerant of singular W0).
Matrix6d SqrtPsd(const Matrix6d& m) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(m);
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

template <int N>
Eigen::Matrix<double, N, 1> Gaussian(std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = n01(rng);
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
  const Matrix6d l0 = SqrtPsd(setup.W0);
  const Matrix3d lm = SqrtPsd([&] {
                        Matrix6d m = Matrix6d::Zero();
                        m.bottomRightCorner<3, 3>() = setup.S_M;
                        return m;
                      }())
                          .bottomRightCorner<3, 3>();
  std::vector<Eigen::Matrix3d> lq;
  for (const auto& m : setup.measurements) lq.push_back(m.Q.llt().matrixL());
  // Phi between consecutive events, computed once.
  std::vector<Matrix6d> phis;
  double t = setup.t_start;
  for (const Event& e : setup.events) {
    phis.push_back(table.Phi(e.t, t));
    t = e.t;
  }
  const std::size_t n_corr = run.corrections.size();
  std::vector<double> sum(n_corr, 0.0), sum_sq(n_corr, 0.0);
  for (int i = 0; i < samples; ++i) {
    std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                      static_cast<std::uint32_t>(i)};
    std::mt19937_64 rng(seq);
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
                               ? models::ExecutedCorrection(v_d, setup.mechanization, rng)
                               : v_d;
      x.tail<3>() += v_a;
      xh.tail<3>() += v_a + lm * Gaussian<3>(rng);
      const double s2 = v_a.squaredNorm();
      sum[c] += s2;
      sum_sq[c] += s2 * s2;
      ++c;
    }
  }
  LinearMonteCarloResult out;
  out.samples = samples;
  for (std::size_t c = 0; c < n_corr; ++c) {
    const double mean = sum[c] / samples;
    const double var = (sum_sq[c] / samples - mean * mean) * samples / (samples - 1.0);
    out.mean_square.push_back(mean);
    out.mean_square_se.push_back(std::sqrt(var / samples));
  }
  return out;
}

}  // namespace lincov
