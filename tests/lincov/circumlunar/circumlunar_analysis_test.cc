#include "lincov/circumlunar/circumlunar_analysis.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "lincov/circumlunar/circumlunar.h"
#include "lincov/circumlunar/circumlunar_monte_carlo.h"
#include "lincov/sampling/statistics.h"
#include "models/constants.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
using lincov::testing::CompareMatrices;

// A run context with `n` worker threads, no cancel flag, no progress.
RunContext Threads(int n) {
  RunContext context;
  context.threads = n;
  return context;
}
using lincov::testing::Tolerance;

const CircumlunarScenario& Scenario() {
  static const CircumlunarScenario s =
      BuildCircumlunarScenario(LoadCircumlunarConfig("configs/levine1963.yaml"));
  return s;
}

const std::vector<Sighting>& Plan() {
  static const std::vector<Sighting> p =
      PlanSightings(Scenario(), CircumlunarInitialCovariances(Scenario()));
  return p;
}

TEST(CircumlunarAnalysis, InitialCovariancesAreTable1InTheLocalFrame) {
  const auto& s = Scenario();
  const InitialCovariances ic = CircumlunarInitialCovariances(s);
  const Vector6d& x = s.reference.tli_state;
  const Vector3d u_r = x.head<3>().normalized();
  const Vector3d u_t = x.head<3>().cross(x.tail<3>()).normalized();
  Matrix3d R;
  R << u_r, u_t.cross(u_r), u_t;
  const Matrix3d wp = R.transpose() * ic.W0.topLeftCorner<3, 3>() * R;
  const Matrix3d pv = R.transpose() * ic.P0.bottomRightCorner<3, 3>() * R;
  const double mi = c::kKmPerStatuteMile, mph = c::kKmPerStatuteMile / c::kSecondsPerHour;
  // Table 1: position deviations 11.92, 2.88, .74 mi; velocity uncertainties 7.81, 4.44, 5.1 mph.
  const Vector3d wp_expected(11.92 * mi, 2.88 * mi, 0.74 * mi);
  const Vector3d pv_expected(7.81 * mph, 4.44 * mph, 5.1 * mph);
  EXPECT_TRUE(CompareMatrices(wp, Matrix3d(wp_expected.cwiseAbs2().asDiagonal()), 1e-12,
                              Tolerance::kRelative));
  EXPECT_TRUE(CompareMatrices(pv, Matrix3d(pv_expected.cwiseAbs2().asDiagonal()), 1e-12,
                              Tolerance::kRelative));
  EXPECT_EQ((ic.W0.topRightCorner<3, 3>().norm()), 0.0);
}

TEST(CircumlunarAnalysis, CorrectionErrorCovarianceAlongAxes) {
  // dv along x, |dv| = 2: magnitude error along x, pointing error across it (theta x dv).
  const Vector3d dv(2.0, 0.0, 0.0);
  const Matrix3d S = CorrectionErrorCovariance(dv * dv.transpose(), 1e-3, 2e-3);
  const Matrix3d expected = Vector3d(4e-6, 16e-6, 16e-6).asDiagonal();
  EXPECT_TRUE(CompareMatrices(S, expected, 1e-18));
}

TEST(CircumlunarAnalysis, ReferenceHasZeroTerminalChanges) {
  const auto& s = Scenario();
  const TerminalVector t =
      TerminalConditions(s, s.reference.perigee_time, s.reference.perigee_state);
  // At the reference perigee every "change" is zero by construction and r.v = 0 there (the
  // event finder's 1e-9 s gives |v_r| < 1e-8 km/s); the heading error is the reference's own
  // plane error at the site (crossrange < 1e-3 km at 200 km range: < 1e-3 deg).
  // (Those zeros are differences of one computation with itself and cannot fail; the
  // differences are checked against independent oracles instead.) The reference's perigee
  // position raised radially by 10 km: the radius change is 10 km = 6.21371 mi, and time, plane,
  // latitude and longitude (the same direction at the same t) do not change (rounding: 1e-9).
  // The same inertial state one hour later: perigee time +1 h, and the Earth has turned under it
  // by omega x 3600 s = 15.0411 deg (IERS omega 7.2921151467e-5 rad/s; the seed's 7.292115e-5
  // differs by 3e-7 deg): longitude change -15.0411 deg (1e-6 deg), latitude and inclination
  // unchanged (the Earth's pole is fixed over the flight in the model: 1e-9 deg).
  {
    Vector6d up = s.reference.perigee_state;
    up.head<3>() += 10.0 * up.head<3>().normalized();
    const TerminalVector d = TerminalConditions(s, s.reference.perigee_time, up);
    EXPECT_NEAR(d(1), 10.0 / 1.609344, 1e-9);  // km per statute mile, exact
    for (int q : {0, 5, 6, 7}) EXPECT_NEAR(d(q), 0.0, 1e-9) << TerminalKeys()[q];
    const TerminalVector later =
        TerminalConditions(s, s.reference.perigee_time + 3600.0, s.reference.perigee_state);
    EXPECT_NEAR(later(0), 1.0, 1e-12);
    EXPECT_NEAR(later(7), -7.2921151467e-5 * 3600.0 * lincov::constants::kRadToDeg, 1e-6);
    EXPECT_NEAR(later(6), 0.0, 1e-9);
    EXPECT_NEAR(later(5), 0.0, 1e-9);
    EXPECT_NEAR(later(1), 0.0, 1e-12);
  }
  EXPECT_LT(std::abs(t(2)), 1e-4);
  EXPECT_LT(std::abs(t(3)), 1e-2);
  EXPECT_LT(std::abs(t(8)), 1e-3);  // crossrange, mi: the site is in the reference's plane
}

TEST(CircumlunarAnalysis, SightingPlanFollowsTheSchedule) {
  const auto& s = Scenario();
  const auto& nav = s.config.navigation;
  ASSERT_GT(Plan().size(), 100u);
  for (const Sighting& g : Plan()) {
    for (double tc : s.point_times) {
      EXPECT_FALSE(g.t >= tc && g.t < tc + nav.quiet_after_correction_h * c::kSecondsPerHour);
    }
    EXPECT_LE(g.t,
              s.reference.perigee_time - nav.last_sighting_before_perigee_h * c::kSecondsPerHour);
  }
  // The horizon is the nearer body's, on the reference (which the plan is made on).
  int moon = 0;
  for (const Sighting& g : Plan()) {
    const Vector6d x =
        s.dynamics.propagator->Propagate(s.reference.tli_time, s.reference.tli_state, g.t);
    const Vector3d r_moon = s.dynamics.ephemeris->State(models::Body::kMoon, g.t).r;
    EXPECT_EQ(g.moon, (x.head<3>() - r_moon).norm() < x.head<3>().norm());
    moon += g.moon ? 1 : 0;
  }
  EXPECT_GT(moon, 0);
  EXPECT_LT(moon, static_cast<int>(Plan().size()));
}

TEST(CircumlunarAnalysis, GuidanceMatrixIsStableInTheStep) {
  // Central differences with steps h and h/4 agree to 2e-3 of the largest entry of each block.
  // Measured: <= 3.4e-4 (points 4-6, where the laws integrate ~3 days to perigee): the
  // integrator's step-sequence jitter (~1e-7 km in an integrated position, propagator test)
  // divided by 2h/4. A law with a branch or a kink inside the step (e.g. a plane flipping sign)
  // differs by O(1) and fails.
  constexpr double kTol = 2e-3;
  const auto& s = Scenario();
  const PerfectRun run = RunPerfect(s, "3");
  double t = s.reference.tli_time;
  Vector6d x = s.reference.tli_state;
  for (int k = 0; k < kCircumlunarPoints; ++k) {
    x = s.dynamics.propagator->Propagate(t, x, s.point_times[k]);
    t = s.point_times[k];
    const Matrix36d a =
        CircumlunarGuidanceMatrix(s, "3", k, t, x, kGuidanceStepKm, kGuidanceStepKms);
    const Matrix36d b =
        CircumlunarGuidanceMatrix(s, "3", k, t, x, kGuidanceStepKm / 4, kGuidanceStepKms / 4);
    // Columns in their own units: compare position and velocity blocks separately.
    EXPECT_TRUE(CompareMatrices(a.leftCols<3>(), b.leftCols<3>(), kTol, Tolerance::kRelative))
        << "point " << k + 1;
    EXPECT_TRUE(CompareMatrices(a.rightCols<3>(), b.rightCols<3>(), kTol, Tolerance::kRelative))
        << "point " << k + 1;
    x = run.state_after[k];
  }
}

// The guidance matrix against the law itself (CircumlunarCorrection) along a direction that is
// not a coordinate axis (issue 20, finding 8): g(x + eps dx) - g(x) - eps G dx must fall as
// eps^2 (order in [1.6, 2.4]); a column swap or a wrong step leaves a first-order remainder.
// dx: 20 km and 0.2 m/s per axis in mixed signs, eps from 4 down to 0.5 (dispersions of the
// order of Table 1's; at smaller eps the integrator's jitter, ~1e-7 km / day in the obtained
// conic, is comparable to the curvature term at points 4-6).
TEST(CircumlunarAnalysis, GuidanceMatrixPassesTaylorTestAgainstTheLaw) {
  const auto& s = Scenario();
  const PerfectRun run = RunPerfect(s, "3");
  double t = s.reference.tli_time;
  Vector6d x = s.reference.tli_state;
  const std::vector<double> eps = {4.0, 2.0, 1.0, 0.5};
  Vector6d dx;
  dx << 20.0, -20.0, 20.0, 2e-4, 2e-4, -2e-4;
  for (int k = 0; k < kCircumlunarPoints; ++k) {
    x = s.dynamics.propagator->Propagate(t, x, s.point_times[k]);
    t = s.point_times[k];
    const Matrix36d g =
        CircumlunarGuidanceMatrix(s, "3", k, t, x, kGuidanceStepKm, kGuidanceStepKms);
    const auto law = [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
      return CircumlunarCorrection(s, "3", k, t, Vector6d(y));
    };
    const std::vector<double> r =
        lincov::testing::TaylorRemainders(law, Eigen::VectorXd(x), Eigen::MatrixXd(g),
                                          Eigen::VectorXd(dx), Eigen::VectorXd::Ones(3), eps);
    const ::testing::AssertionResult order = lincov::testing::ExpectSecondOrder(r, eps, 1.6, 2.4);
    std::printf("point %d:\n%s", k + 1, order.message());
    EXPECT_TRUE(order) << "point " << k + 1;
    x = run.state_after[k];
  }
}

TEST(CircumlunarAnalysis, FilterCovarianceIsTheJointEstimateBlock) {
  const auto& s = Scenario();
  const CircumlunarLinear lin =
      AnalyseCircumlunarLinear(s, "1", CircumlunarInitialCovariances(s), Plan());
  // The filter's model is the truth's, so its P equals the joint Sigma's ee block (1e-9: the two
  // are updated by algebraically identical but differently rounded products).
  EXPECT_TRUE(CompareMatrices(lin.filter_P_last, lin.sigma_last.bottomRightCorner<6, 6>(), 1e-9,
                              Tolerance::kRelative));
}

// Linear theory against the Monte Carlo of the nonlinear laws and the extended Kalman filter in
// the linear regime: every error source of Table 1 scaled by 0.01 (initial errors, sextant and
// horizon errors). At the seed's full errors they differ, and shrink together as the errors
// shrink (measured, procedure 1 point 6: MC/linear 2.4 at 0.1 of the initial errors; the
// filter's estimation error 1.4x its linear sigma at the seed's sextant errors, 1.0x at 1/100):
// the nonlinearity the closing note and the report describe. The bias is second order in the
// errors. Measured with this seed at 0.03 and at 0.01: the MC/linear ratio of every figure
// agrees between the two to < 2 % (largest change procedure 1 point 6, 1.028 -> 1.012), i.e. a
// nonlinear bias of ~0.2 % at 0.01; the allowance kNonlinearBias = 2 % covers it with margin.
// (The ratios themselves, 0.92-1.08 with most near 0.94, are the same at both scales: the
// sampling fluctuation of these 400 common-random-number flights, ~1.6 SE.)
// Every RMS correction and terminal quantity (15 x 4 procedures = 60 figures) must lie within its
// Monte Carlo interval at the Bonferroni level for a family false-failure rate of 1 % (z = 3.77 on
// the mean square, the normal interval of lincov/sampling/statistics.h, whose standard error is
// recovered from the reported 95 % upper end), widened by kNonlinearBias of the linear value.
// Power at N = 400: an RMS has a relative standard error of ~2-4 %, so one figure's bound is
// +-8-14 %; a 10 % error common to the linear theory (every figure x 1.1, or x 0.9) must be
// rejected by at least one figure (measured: 36 and 3 of the 60; x 0.9 is caught by few because
// this sample lies ~6 % below the linear values). Per-figure power at 10 % needs N ~ 1500 (4x
// this test's ~70 s), beyond the suite's time budget.
TEST(CircumlunarAnalysis, LinearMatchesMonteCarloInTheLinearRegime) {
  constexpr double kFamilyFalseFailure = 0.01;
  constexpr int kFigures = 4 * (kCircumlunarPoints + kTerminalQuantities);
  constexpr double kNonlinearBias = 0.02;
  constexpr int kPowerFigures = 1;
  const boost::math::normal unit;
  const double z95 = boost::math::quantile(unit, 0.5 + 0.5 * kConfidence95);
  const double z = boost::math::quantile(unit, 1.0 - kFamilyFalseFailure / (2.0 * kFigures));
  const CircumlunarScenario s = BuildCircumlunarScenario(LoadCircumlunarConfig(
      "configs/levine1963.yaml",
      {"initial_errors.scale=0.01", "navigation.sextant_arcsec=0.1",
       "navigation.earth_horizon_mi=0.01", "navigation.moon_horizon_mi=0.005"}));
  const InitialCovariances ic = CircumlunarInitialCovariances(s);
  const std::vector<Sighting> plan = PlanSightings(s, ic);
  constexpr int kSamples = 400;
  // linear inside the figure's bound, for the linear value scaled by `error`.
  const auto inside = [&](const SampleStatistic& st, double linear) {
    const double ms = st.rms * st.rms;
    const double se = (st.hi * st.hi - ms) / z95;
    const double lo = std::sqrt(std::max(0.0, ms - z * se)), hi = std::sqrt(ms + z * se);
    return linear * (1.0 + kNonlinearBias) >= lo && linear * (1.0 - kNonlinearBias) <= hi;
  };
  int figures = 0, rejected_high = 0, rejected_low = 0;
  const auto check = [&](const SampleStatistic& st, double linear, const std::string& what) {
    ++figures;
    EXPECT_TRUE(inside(st, linear)) << what << ": linear " << linear << ", MC " << st.rms;
    rejected_high += inside(st, 1.1 * linear) ? 0 : 1;
    rejected_low += inside(st, 0.9 * linear) ? 0 : 1;
    std::printf("%s: linear %.4g, MC %.4g (ratio %.3f) [%.4g, %.4g]\n", what.c_str(), linear,
                st.rms, st.rms / linear, st.lo, st.hi);
  };
  for (const char* id : {"1", "2", "3", "4"}) {
    const CircumlunarLinear lin = AnalyseCircumlunarLinear(s, id, ic, plan);
    const CircumlunarMonteCarlo mc =
        RunCircumlunarMonteCarlo(s, id, ic, plan, lin, kSamples, 1963, Threads(2));
    EXPECT_EQ(mc.failed, 0) << mc.first_failure;
    for (int k = 0; k < kCircumlunarPoints; ++k) {
      check(mc.dv_mph[k], lin.rms_mph[k],
            std::string("procedure ") + id + " point " + std::to_string(k + 1));
    }
    for (int q = 0; q < kTerminalQuantities; ++q) {
      check(mc.terminal[q], lin.terminal_rms(q),
            std::string("procedure ") + id + " " + TerminalKeys()[q]);
    }
  }
  EXPECT_EQ(figures, kFigures);
  std::printf("a 10 %% linear error rejected by %d (x 1.1) and %d (x 0.9) of %d figures\n",
              rejected_high, rejected_low, figures);
  EXPECT_GE(rejected_high, kPowerFigures);
  EXPECT_GE(rejected_low, kPowerFigures);
}

// With ten times Table 1's errors some flights fail (measured: 27 % of procedure 1's; the
// perilune law's conic undefined at point 2, or an impact). Each failure must say why in the
// guidance's or the flight's terms, not as the integrator's "non-finite state".
TEST(CircumlunarAnalysis, FailuresAreNamed) {
  const CircumlunarScenario s = BuildCircumlunarScenario(
      LoadCircumlunarConfig("configs/levine1963.yaml", {"initial_errors.scale=10"}));
  const InitialCovariances ic = CircumlunarInitialCovariances(s);
  const std::vector<Sighting> plan = PlanSightings(s, ic);
  const CircumlunarLinear lin = AnalyseCircumlunarLinear(s, "1", ic, plan);
  int failed = 0;
  constexpr int kSamples = 24;
  for (int i = 0; i < kSamples; ++i) {
    const CircumlunarSample r = FlyCircumlunarSample(s, "1", ic, plan, lin, 1963, i);
    if (r.ok) continue;
    ++failed;
    EXPECT_EQ(r.failure.find("non-finite state"), std::string::npos) << r.failure;
  }
  EXPECT_GT(failed, 0);
  EXPECT_LT(failed, kSamples);
}

TEST(CircumlunarAnalysis, MonteCarloIsIndependentOfThreads) {
  const auto& s = Scenario();
  const InitialCovariances ic = CircumlunarInitialCovariances(s);
  const CircumlunarLinear lin = AnalyseCircumlunarLinear(s, "rule", ic, Plan());
  const CircumlunarMonteCarlo a =
      RunCircumlunarMonteCarlo(s, "rule", ic, Plan(), lin, 8, 7, Threads(1));
  const CircumlunarMonteCarlo b =
      RunCircumlunarMonteCarlo(s, "rule", ic, Plan(), lin, 8, 7, Threads(2));
  for (int k = 0; k < kCircumlunarPoints; ++k) EXPECT_EQ(a.dv_mph[k].rms, b.dv_mph[k].rms);
  for (int q = 0; q < kTerminalQuantities; ++q) EXPECT_EQ(a.terminal[q].rms, b.terminal[q].rms);
  // Common random numbers: sample 0 of two procedures sees the same injection errors, so their
  // first correction (position guidance in both) is identical.
  const CircumlunarLinear lin1 = AnalyseCircumlunarLinear(s, "1", ic, Plan());
  EXPECT_EQ(FlyCircumlunarSample(s, "1", ic, Plan(), lin1, 7, 0).dv_mph[0],
            FlyCircumlunarSample(s, "rule", ic, Plan(), lin, 7, 0).dv_mph[0]);
}

}  // namespace
}  // namespace lincov
