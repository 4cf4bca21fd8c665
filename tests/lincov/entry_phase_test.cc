#include "lincov/entry_phase.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "lincov/config_loader.h"
#include "lincov/covariance_events.h"
#include "lincov/lunar_return.h"
#include "lincov/lunar_return_run.h"
#include "lincov/psd_check.h"
#include "models/constants.h"
#include "models/kepler.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
using testing::CompareMatrices;
using testing::Tolerance;

constexpr char kConfig[] = "configs/mclean1966.yaml";

// ---------------------------------------------------------------------------------------------
// Pieces that need no scenario.

TEST(SamplingFactor, ReproducesFullRankAndSingularCovariances) {
  std::srand(7);
  const Matrix6d q = Eigen::HouseholderQR<Matrix6d>(Matrix6d::Random()).householderQ();
  // Mixed scales as in W (km^2 and km^2/s^2): D C D with D = diag(1 km, 1e-3 km/s).
  Vector6d d;
  d << 1, 1, 1, 1e-3, 1e-3, 1e-3;
  Vector6d lambda;
  lambda << 3.0, 1.0, 0.5, 0.2, 0.1, 0.05;
  const Matrix6d full = Symmetrize(d.asDiagonal() * q * lambda.asDiagonal() * q.transpose() *
                                   d.asDiagonal());
  // Rank 3: exactly singular, as W can be when no error enters some directions.
  lambda << 3.0, 1.0, 0.5, 0.0, 0.0, 0.0;
  const Matrix6d singular = Symmetrize(d.asDiagonal() * q * lambda.asDiagonal() * q.transpose() *
                                       d.asDiagonal());
  for (const Matrix6d& w : {full, singular}) {
    const Matrix6d f = SamplingFactor(w);
    // F F^T = W to rounding: a 6x6 eigen-decomposition of a unit-diagonal matrix is backward
    // stable to ~10 eps; 1e-13 of the largest entry leaves a factor 20 of margin.
    EXPECT_TRUE(CompareMatrices(f * f.transpose(), w, 1e-13, Tolerance::kRelative));
  }
  Matrix6d bad = full;
  bad(0, 0) = -1.0;
  EXPECT_THROW(SamplingFactor(bad), NumericalError);
}

TEST(DrawSample, IsAFunctionOfSeedAndIndexAndHasCovarianceW) {
  const Matrix6d f = Matrix6d::Identity();
  EXPECT_EQ(DrawSample(f, 1965, 17), DrawSample(f, 1965, 17));
  EXPECT_NE(DrawSample(f, 1965, 17), DrawSample(f, 1965, 18));
  EXPECT_NE(DrawSample(f, 1965, 17), DrawSample(f, 1966, 17));
  // Sample covariance of N draws of F z: each diagonal entry of (1/N) sum dx dx^T has standard
  // deviation sqrt(2/N) W_ii for Gaussian dx; 5 sigma bounds (chance of a false failure < 1e-5
  // over the 6 entries) and off-diagonals: sd 1/sqrt(N) sqrt(W_ii W_jj (1 + rho^2)) <= ...
  constexpr int kN = 20000;
  Matrix6d l = Matrix6d::Zero();
  l.diagonal() << 1.0, 2.0, 0.5, 1e-3, 2e-3, 3e-3;
  l(1, 0) = 0.7;
  l(4, 3) = -1e-3;
  const Matrix6d w = l * l.transpose();
  const Matrix6d factor = SamplingFactor(w);
  Matrix6d cov = Matrix6d::Zero();
  for (int i = 0; i < kN; ++i) {
    const Vector6d x = DrawSample(factor, 42, i);
    cov += x * x.transpose();
  }
  cov /= kN;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      // Var of the (i, j) sample moment of a zero-mean Gaussian: (W_ii W_jj + W_ij^2) / N.
      const double sd = std::sqrt((w(i, i) * w(j, j) + w(i, j) * w(i, j)) / kN);
      EXPECT_NEAR(cov(i, j), w(i, j), 5.0 * sd) << i << "," << j;
    }
  }
}

// The normal-approximation interval of MeanSquareInterval against the exact chi-square interval
// for Gaussian deviations (Boost.Math quantiles), and its coverage by simulation.
TEST(MeanSquareInterval, AgreesWithChiSquareForGaussianAndCovers) {
  constexpr int kN = 1000;
  const double sigma = 2.0;
  // Gaussian: E[d^2] = sigma^2, sd(d^2) = sqrt(2) sigma^2.
  const double ms = sigma * sigma;
  const double se = std::sqrt(2.0) * sigma * sigma / std::sqrt(double(kN));
  const auto [lo, hi] = MeanSquareInterval(ms, se);
  const boost::math::chi_squared chi(kN);
  const double chi_lo = std::sqrt(kN * ms / boost::math::quantile(chi, 0.975));
  const double chi_hi = std::sqrt(kN * ms / boost::math::quantile(chi, 0.025));
  // Both are 95 % intervals for sigma; they differ at O(1/sqrt(N)) of their width (skewness of
  // chi-square): 5 % of the width is that bound for N = 1000 (measured difference ~2.5 %).
  const double width = chi_hi - chi_lo;
  EXPECT_NEAR(lo, chi_lo, 0.05 * width);
  EXPECT_NEAR(hi, chi_hi, 0.05 * width);

  // Coverage: 400 experiments of N = 200 Gaussian deviations with a known sigma. The count
  // covering sigma is Binomial(400, ~0.95): sd 4.4; the band 0.91 .. 0.99 is > 4 sd wide on each
  // side of 0.95, minus the small O(1/sqrt(N)) undercoverage of the normal approximation.
  constexpr int kExperiments = 400, kSamples = 200;
  std::mt19937_64 gen(99);
  std::normal_distribution<double> normal(0.0, sigma);
  int covered = 0;
  for (int e = 0; e < kExperiments; ++e) {
    std::vector<double> sq(kSamples);
    double m = 0.0;
    for (double& s : sq) {
      const double x = normal(gen);
      s = x * x;
      m += s;
    }
    m /= kSamples;
    double var = 0.0;
    for (double s : sq) var += (s - m) * (s - m);
    var /= kSamples - 1;
    const auto [l, h] = MeanSquareInterval(m, std::sqrt(var / kSamples));
    if (l <= sigma && sigma <= h) ++covered;
  }
  const double coverage = double(covered) / kExperiments;
  EXPECT_GT(coverage, 0.91);
  EXPECT_LT(coverage, 0.99);
}

TEST(MakeEntryTables, TotalsAreDeviationsForFtaAndRootSumSquaresForFls) {
  EntryStatistics s;
  s.entry_range_deviation_km = {3.0, 2.5, 3.5, 3.1, 0.0, 0.1};
  s.landing_time_deviation_s = {4.0, 3.0, 5.0, 4.2, 0.0, 0.1};
  s.samples = 10;
  s.failed = 1;
  const EntryTables fta = MakeEntryTables(s, std::nullopt, std::nullopt);
  EXPECT_EQ(fta.entry_range_total_rms_km, 3.0);
  EXPECT_EQ(fta.landing_time_total_rms_s, 4.0);
  EXPECT_EQ(fta.entry_range_total_rms_km_ci95.second, 3.5);
  EXPECT_EQ(fta.entry_samples_failed, 1);
  const EntryTables fls = MakeEntryTables(s, 4.0, 3.0);
  // 3-4-5 triangles: exact in floating point.
  EXPECT_EQ(fls.entry_range_total_rms_km, 5.0);
  EXPECT_EQ(fls.landing_time_total_rms_s, 5.0);
  EXPECT_DOUBLE_EQ(fls.entry_range_total_rms_km_linear, std::hypot(3.1, 4.0));
  EXPECT_DOUBLE_EQ(fls.landing_time_total_rms_s_ci95.first, std::hypot(3.0, 3.0));
}

// ---------------------------------------------------------------------------------------------
// On the scenario of configs/mclean1966.yaml, built once.

class EntryPhaseTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = std::make_unique<LunarReturnScenario>(BuildLunarReturn(LoadScenarioConfig(kConfig)));
    const auto start = std::chrono::steady_clock::now();
    results_ = std::make_unique<LunarReturnResults>(RunLunarReturn(*scenario_, 2));
    run_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  static void TearDownTestSuite() {
    results_.reset();
    scenario_.reset();
  }
  static const LunarReturnScenario& sc() { return *scenario_; }
  static const CaseResult& Case(const std::string& id) {
    for (const CaseResult& cr : results_->cases) {
      if (cr.config.id == id) return cr;
    }
    throw std::out_of_range("no case " + id);
  }
  static const models::EarthRotation& earth() { return *scenario_->dynamics.earth; }
  static const models::LandingSite& site() { return scenario_->spec.site; }

  static std::unique_ptr<LunarReturnScenario> scenario_;
  static std::unique_ptr<LunarReturnResults> results_;
  static double run_seconds_;
};
std::unique_ptr<LunarReturnScenario> EntryPhaseTest::scenario_;
std::unique_ptr<LunarReturnResults> EntryPhaseTest::results_;
double EntryPhaseTest::run_seconds_ = 0.0;

// The one landing model (DESIGN.md): the reference evaluated at its own entry state has zero
// crossrange and the reference's phi and t_L.
TEST_F(EntryPhaseTest, ReferenceAtEntryHasZeroCrossrangeAndItsOwnPhiAndLandingTime) {
  const transition::LunarReturnReference& ref = sc().reference;
  const models::LandingConditions l =
      models::EvaluateLanding(ref.entry_time, ref.entry_state, earth(), site());
  // The targeting residuals (Ceres final cost <= 1e-10 km^2, i.e. residuals <= 1.4e-5 km) bound
  // the crossrange and R_earth * (phi error); 1e-4 km leaves a margin of 7.
  EXPECT_NEAR(l.crossrange_km, 0.0, 1e-4);
  EXPECT_NEAR(l.entry_range_angle, ref.entry_range_angle, 1e-4 / c::kRadiusEarth);
  // t_L = t_E + t_F(phi): a phi error of 1.6e-8 rad moves t_F by 1.3e-5 s; 1e-4 s margin.
  EXPECT_NEAR(l.landing_time - ref.landing_time, 0.0, 1e-4);
}

TEST_F(EntryPhaseTest, ReferenceAgainstItselfHasZeroDeviationsAndTwoBodyStaysClose) {
  const double t3 = Case("1a").fta.engine.corrections.back().t;
  const Vector6d x = sc().table->State(t3);
  const LandingDeviations d = LandingDeviationFromState(t3, x, x, earth(), site());
  ASSERT_TRUE(d.ok) << d.failure;
  // Same input, same arithmetic: exactly zero.
  EXPECT_EQ(d.AsVector(), Vector4d::Zero());
  // Two-body from the final correction versus the integrated (Moon, Sun) reference: the
  // third-body perturbation over the last 8.6 h (tidal acceleration ~1e-4 of the Earth's at
  // 80000 km) moves the entry point and time by at most tens of km and s. Only differences are
  // reported; this bounds the size of what cancels.
  const EntryLanding e = LandingFromState(t3, x, earth(), site());
  ASSERT_TRUE(e.ok) << e.failure;
  const double dt_entry = (t3 + e.time_to_entry_s) - sc().reference.entry_time;
  fmt::print("two-body from t3 vs integrated reference: entry time {:+.3f} s, phi {:+.4f} km, "
             "CR {:+.4f} km, t_L {:+.3f} s, perigee radius {:+.4f} km\n",
             dt_entry,
             c::kRadiusEarth * (e.landing.entry_range_angle - sc().reference.entry_range_angle),
             e.landing.crossrange_km, e.landing.landing_time - sc().reference.landing_time,
             e.perigee_radius_km - sc().reference.perigee_radius_km);
  EXPECT_LT(std::abs(dt_entry), 60.0);
  EXPECT_LT(std::abs(e.landing.crossrange_km), 50.0);
}

TEST_F(EntryPhaseTest, PrintTables) {
  fmt::print("RunLunarReturn (8 cases, FTA + FLS (C5) + FLS (C4), {} samples): {:.3f} s\n",
             sc().config.entry.samples, run_seconds_);
  for (const CaseResult& cr : results_->cases) {
    const EntryTables& a = cr.fta.entry;
    const EntryTables& b = cr.fls.entry;
    const EntryTables& b4 = *cr.fls.entry_c4;
    fmt::print(
        "{}: hp {:.3f} ({:.3f}) | {:.3f} ({:.3f}) | c4 {:.3f}; CR {:.3f} ({:.3f}) | {:.3f} "
        "({:.3f}) | c4 {:.3f}; ER {:.2f} ({:.2f}) | {:.2f} ({:.2f}) adj {:.1f} tot {:.1f} | c4 "
        "{:.2f} tot {:.1f}; tL {:.3f} ({:.3f}) | {:.3f} ({:.3f}) adj {:.1f} tot {:.1f} | c4 {:.3f} "
        "tot {:.1f}; failed {} {} {}\n",
        cr.config.id, a.perigee_altitude_rms_km, a.perigee_altitude_rms_km_linear,
        b.perigee_altitude_rms_km, b.perigee_altitude_rms_km_linear, b4.perigee_altitude_rms_km,
        a.crossrange_rms_km, a.crossrange_rms_km_linear, b.crossrange_rms_km,
        b.crossrange_rms_km_linear, b4.crossrange_rms_km, a.entry_range_deviation_rms_km,
        a.entry_range_deviation_rms_km_linear, b.entry_range_deviation_rms_km,
        b.entry_range_deviation_rms_km_linear, *cr.fls.entry_range_adjustment_rms_km,
        b.entry_range_total_rms_km, b4.entry_range_deviation_rms_km, b4.entry_range_total_rms_km,
        a.landing_time_deviation_rms_s, a.landing_time_deviation_rms_s_linear,
        b.landing_time_deviation_rms_s, b.landing_time_deviation_rms_s_linear,
        *cr.fls.landing_time_adjustment_rms_s, b.landing_time_total_rms_s,
        b4.landing_time_deviation_rms_s, b4.landing_time_total_rms_s, a.entry_samples_failed,
        b.entry_samples_failed, b4.entry_samples_failed);
  }
}

}  // namespace
}  // namespace lincov
