#include "lincov/mars_approach/mars_approach_monte_carlo.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lincov/mars_approach/mars_approach_dispersion.h"
#include "models/constants.h"
#include "tests/lincov/mars_approach/mars_approach_test_util.h"

namespace lincov {
namespace {

namespace c = constants;
using testing::SmallMarsConfig;

/// The error frame of the setup's final midcourse state: V, in-plane normal V x h, orbit normal.
struct ErrorFrame {
  Vector3d v, n, h;
};
ErrorFrame FrameOf(const Vector6d& x) {
  ErrorFrame f;
  f.v = x.tail<3>().normalized();
  f.h = x.head<3>().cross(x.tail<3>()).normalized();
  f.n = f.v.cross(f.h);
  return f;
}

// The Monte Carlo's draws against the linear model's velocity covariance (exact second moments,
// MidcourseVelocityCovariance): the sample covariance of MidcourseErrorSample over N = 20000
// samples of pattern A (along V) and B (along V x h). Sampling: the relative standard error of a
// second moment is sqrt(2 / N) = 1 % on the main axis (4 % is 4 of them); the small
// across/normal terms are products e sin(eps) with kurtosis ~9, standard error ~2 % (10 %). A
// sigma of the wrong axis (in-plane for out-of-plane: 1.8 vs 0.7 deg) moves the normal term by
// (1.8 / 0.7)^2 = 6.6x.
TEST(MarsApproachMonteCarloTest, DrawsHaveTheLinearModelsVelocityCovariance) {
  const MarsApproachConfig cfg = SmallMarsConfig();
  const MarsApproachNominal nominal = BuildMarsApproachNominal(cfg);
  const mars::ApproachSetup setup(cfg, nominal);
  const ErrorFrame f = FrameOf(setup.x_frame);
  constexpr int kN = 20000;
  for (int p = 0; p < 2; ++p) {
    const MidcoursePattern pattern = mars::kPatterns[p];
    const Vector3d along = p == 0 ? f.v : f.n, across = p == 0 ? f.n : f.v;
    Matrix3d sample = Matrix3d::Zero();
    for (int k = 0; k < kN; ++k) {
      const Vector3d dv = MidcourseErrorSample(cfg, p, k, along, across, f.h);
      sample += dv * dv.transpose() / kN;
    }
    const Matrix3d w =
        MidcourseVelocityCovariance(setup.x_frame, pattern, cfg.dv_sigma_mps / mars::kMpsPerKms,
                                    cfg.pointing_in_plane_sigma_deg * c::kDegToRad,
                                    cfg.pointing_out_of_plane_sigma_deg * c::kDegToRad);
    EXPECT_NEAR(along.dot(sample * along), along.dot(w * along), 0.04 * along.dot(w * along))
        << PatternName(pattern);
    EXPECT_NEAR(across.dot(sample * across), across.dot(w * across), 0.1 * across.dot(w * across))
        << PatternName(pattern);
    EXPECT_NEAR(f.h.dot(sample * f.h), f.h.dot(w * f.h), 0.1 * f.h.dot(w * f.h))
        << PatternName(pattern);
  }
}

// The propagated samples against the linear W (its own path: the STM and the engine's
// PropagateCovariance) at T_p = 2.2 days, where the dispersions (< 2000 km at 570 000 km) are
// nearly linear: the sample variance of the position along r, along the in-plane normal and
// along h within 4 standard errors of a variance, 4 sqrt(2 / N) = 23 % for N = 600, plus 2 % for
// the second-order terms. Same seed, 1 and 2 threads: the states bit-identical.
TEST(MarsApproachMonteCarloTest, SamplesMatchTheLinearDispersionAndIgnoreThreads) {
  const MarsApproachConfig cfg = SmallMarsConfig(600);
  const MarsApproachNominal nominal = BuildMarsApproachNominal(cfg);
  const mars::ApproachSetup setup(cfg, nominal);
  RunContext one;
  one.threads = 1;
  RunContext two;
  two.threads = 2;
  const mars::ApproachMonteCarlo mc = mars::RunApproachMonteCarlo(setup, one);
  const mars::ApproachMonteCarlo mc2 = mars::RunApproachMonteCarlo(setup, two);
  const std::size_t j = setup.EvalIndex(2.2);
  const Vector6d xn = setup.NominalAt(2.2 * c::kSecondsPerDay);
  const ErrorFrame f = FrameOf(xn);
  const Vector3d r_hat = xn.head<3>().normalized(), t_hat = f.h.cross(r_hat);
  for (int p = 0; p < 2; ++p) {
    const Matrix6d w = mars::LinearW(setup, p, 2.2 * c::kSecondsPerDay);
    Matrix3d sample = Matrix3d::Zero();
    for (int k = 0; k < cfg.samples; ++k) {
      ASSERT_EQ(mc[p][k].size(), setup.eval.size());
      for (std::size_t e = 0; e < setup.eval.size(); ++e) ASSERT_EQ(mc[p][k][e], mc2[p][k][e]);
      const Vector3d dr = mc[p][k][j].head<3>() - xn.head<3>();
      sample += dr * dr.transpose() / cfg.samples;
    }
    const Matrix3d w_rr = w.topLeftCorner<3, 3>();
    for (const Vector3d& u : {r_hat, t_hat, f.h}) {
      EXPECT_NEAR(u.dot(sample * u), u.dot(w_rr * u), 0.25 * u.dot(w_rr * u))
          << PatternName(mars::kPatterns[p]) << " along " << u.transpose();
    }
  }
}

}  // namespace
}  // namespace lincov
