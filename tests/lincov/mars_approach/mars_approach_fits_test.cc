#include "lincov/mars_approach/mars_approach_fits.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "lincov/mars_approach/mars_approach_config.h"
#include "models/approach_guidance.h"
#include "models/constants.h"
#include "models/ephemeris.h"
#include "models/kepler.h"
#include "models/time_scales.h"
#include "reports/figure.h"
#include "tests/lincov/mars_approach/mars_approach_test_util.h"
#include "tests/models/low_precision_ephemeris.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

namespace c = constants;
using testing::SmallMarsConfig;
using testing::SmallMarsResults;
using testing::SmallMarsRow;

// --- Linear statistics ---

// The r_p gradient (Jet) against central differences of models::PerigeeRadius (steps 1e-3 km,
// 1e-6 km/s: truncation ~1e-9 relative).
TEST(MarsApproachFitsTest, PeriapsisGradientMatchesFiniteDifferences) {
  const MarsApproachNominal n = BuildMarsApproachNominal(SmallMarsConfig());
  const Vector6d x = n.StateBefore(c::kSecondsPerDay);
  Eigen::VectorXd h(6);
  h << 1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 1e-6;
  const Eigen::MatrixXd fd = lincov::testing::CentralDifferenceJacobian(
      [&](const Eigen::VectorXd& y) {
        Eigen::VectorXd out(1);
        out(0) = models::PerigeeRadius(Vector6d(y), n.mu);
        return out;
      },
      Eigen::VectorXd(x), h);
  EXPECT_TRUE(lincov::testing::CompareMatrices(PeriapsisRadiusGradient(x, n.mu).transpose(), fd,
                                               1e-6, lincov::testing::Tolerance::kRelative));
}

// The linear scatter is the conditional sigma of dr_p given D: compare with the residual of a
// least-squares line through N samples drawn from N(0, W) (independent: eigen-decomposition
// square root, std::normal_distribution). Sampling bound: the residual variance's relative
// standard error is sqrt(2 / N) = 0.45 % for N = 100000, so 5 sigma = 2.2 % on the variance,
// 1.2 % on the sigma.
TEST(MarsApproachFitsTest, LinearScatterEqualsSampledConditionalSigma) {
  const MarsApproachConfig cfg = SmallMarsConfig();
  const MarsApproachNominal n = BuildMarsApproachNominal(cfg);
  for (MidcoursePattern p : {MidcoursePattern::kAlongV, MidcoursePattern::kNormalV}) {
    const double tb = c::kSecondsPerDay;
    const Matrix6d w = FinalMidcourseDispersion(n, cfg, p, tb);
    const Vector6d x = n.StateBefore(tb);
    Vector6d a = Vector6d::Zero();
    a.head<3>() = models::DeviationDirection(x, c::kPi / 2, 10.0 * c::kDegToRad);
    const Vector6d g = PeriapsisRadiusGradient(x, n.mu);
    const ConditionalFit fit = ConditionalLinearFit(a, g, w);

    Eigen::SelfAdjointEigenSolver<Matrix6d> es(w);
    const Matrix6d root =
        es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal;
    constexpr int kN = 100000;
    double sdd = 0, sdy = 0, syy = 0;
    for (int i = 0; i < kN; ++i) {
      Vector6d z;
      for (int k = 0; k < 6; ++k) z(k) = normal(rng);
      const Vector6d dx = root * z;
      const double d = a.dot(dx), y = g.dot(dx);
      sdd += d * d, sdy += d * y, syy += y * y;  // zero-mean model: no intercept
    }
    const double resid = std::sqrt((syy - sdy * sdy / sdd) / (kN - 1));
    EXPECT_NEAR(fit.scatter, resid, 0.012 * resid) << PatternName(p);
    EXPECT_NEAR(fit.slope, sdy / sdd, 0.02 * std::abs(fit.slope)) << PatternName(p);
  }
}
// The fits on points of known answer: y = 3 + 2 d exactly gives slope 2 and zero residual (line
// and parabola); y = 1 - d + 0.5 d^2 has zero parabola residual and a line residual equal to the
// parabola's distance from its least-squares line (the residual of d^2 on [1, d], times 0.5,
// with n - 2 degrees of freedom); alternating +-e about a line leaves e_i - mean(e). Rounding
// only: 1e-12.
TEST(MarsApproachFitsTest, LineAndParabolaFitsRecoverKnownPoints) {
  std::vector<double> d, line, parab, noisy;
  const int n = 11;
  for (int i = 0; i < n; ++i) {
    const double x = -5.0 + i;
    d.push_back(x);
    line.push_back(3.0 + 2.0 * x);
    parab.push_back(1.0 - x + 0.5 * x * x);
    noisy.push_back(3.0 + 2.0 * x + (i % 2 == 0 ? 0.25 : -0.25));
  }
  const auto [k, s] = FitLine(d, line);
  EXPECT_NEAR(k, 2.0, 1e-12);
  EXPECT_NEAR(s, 0.0, 1e-12);
  EXPECT_NEAR(mars::QuadraticResidual(d, line), 0.0, 1e-12);
  EXPECT_NEAR(mars::QuadraticResidual(d, parab), 0.0, 1e-12);
  // d symmetric about 0: d^2's least-squares line is its mean (10), the residual sum of squares
  // sum (d^2 - 10)^2 = 858.
  EXPECT_NEAR(FitLine(d, parab).second, 0.5 * std::sqrt(858.0 / (n - 2)), 1e-12);
  EXPECT_NEAR(FitLine(d, parab).first, -1.0, 1e-12);
  // +-0.25 alternating (six +, five -): orthogonal to d (symmetric), not to 1, so the slope
  // stays 2 and the residuals are e_i - mean(e), mean(e) = 0.25 / 11: RSS = n 0.25^2 -
  // 0.25^2 / n.
  EXPECT_NEAR(FitLine(d, noisy).first, 2.0, 1e-12);
  EXPECT_NEAR(FitLine(d, noisy).second, 0.25 * std::sqrt((n - 1.0 / n) / (n - 2)), 1e-12);
}

}  // namespace
}  // namespace lincov
