#include "lincov/mars_approach/mars_approach_tables.h"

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

// --- Table I against the seed ---

// Issue 9 acceptance: the measurement and cut-off rows within 10 % of the seed's Table I where
// the physics is the same (sigma_D = r sigma_theta with the seed's own range, and the eq. (3)
// sensitivity). The pattern A measurement at 0.5 day is NOT within 10 % (1.6 vs 6.2 km): the
// sigma_D agrees (below) but our regression slope dr_p/dD is 0.23, not the seed's 0.93, because
// the 2 m/s error along V gives a ~600 s arrival-time error whose projection on D is
// uncorrelated with r_p (see the report notes); that row is checked for its mechanism instead.
TEST(MarsApproachTablesTest, TableIMeasurementAndCutoffRows) {
  using P = MidcoursePattern;
  EXPECT_NEAR(SmallMarsRow(2.2, P::kAlongV).measurement_km, 26.0, 2.6);
  EXPECT_NEAR(SmallMarsRow(2.2, P::kNormalV).measurement_km, 29.5, 2.95);
  EXPECT_NEAR(SmallMarsRow(0.5, P::kNormalV).measurement_km, 6.0, 0.6);
  EXPECT_NEAR(SmallMarsRow(2.2, P::kAlongV).cutoff_km, 17.0, 1.7);
  EXPECT_NEAR(SmallMarsRow(0.5, P::kAlongV).cutoff_km, 4.0, 0.4);
  // sigma_D at 0.5 day against the seed's own (6.2 km / 0.93): the range 0.5 day out agrees.
  EXPECT_NEAR(SmallMarsRow(0.5, P::kAlongV).sigma_d_km, 6.2 / 0.93, 0.1 * 6.2 / 0.93);
  // Eq. (7): sigma_D = r sigma_theta at theta_n = 90 deg.
  EXPECT_NEAR(SmallMarsRow(2.2, P::kAlongV).sigma_d_km, 570000.0 * 10.0 * c::kArcsecToRad, 1e-6);
  // The mechanism of the 0.5-day pattern-A difference: a large along-track (range) dispersion
  // for A (> 1000 km), small for B (the seed: < 100 km at the SOI).
  EXPECT_GT(SmallMarsRow(0.5, P::kAlongV).sigma_r_along_km, 1000.0);
  EXPECT_LT(SmallMarsRow(2.2, P::kNormalV).sigma_r_along_km, 100.0);
  // Pattern B's slope matches the seed's 1.06 ... 0.90 within 10 %.
  EXPECT_NEAR(SmallMarsRow(2.2, P::kNormalV).slope, 1.06, 0.106);
  EXPECT_NEAR(SmallMarsRow(0.5, P::kNormalV).slope, 0.90, 0.09);
  // Linear and Monte Carlo agree where the dispersions are small (pattern A, 2.2 days): the MC
  // sigma of 300 samples has ~4 % standard error and the dynamics are nearly linear there: 20 %.
  EXPECT_NEAR(SmallMarsRow(2.2, P::kAlongV).scatter_mc_km, SmallMarsRow(2.2, P::kAlongV).scatter_km,
              0.2 * SmallMarsRow(2.2, P::kAlongV).scatter_km);
  // Totals are root sums of squares of the rows.
  const Table1Row& r = SmallMarsRow(0.5, P::kNormalV);
  EXPECT_NEAR(r.total_km,
              std::sqrt(r.measurement_km * r.measurement_km + r.scatter_km * r.scatter_km +
                        r.cutoff_km * r.cutoff_km),
              1e-9);
}

// Why pattern A's 0.5-day measurement row is ~1.6 km, not the seed's 6.2 km (= 0.93 r
// sigma_theta): with D perpendicular to r_n (the seed's theta_n = 90 deg) the along-track
// dispersion enters D through cos(gamma) = h / (r V). The oracles: the Monte Carlo slope through
// trajectories propagated numerically (not through W), and the geometry of the nominal state.
TEST(MarsApproachTablesTest, PatternAAtHalfDaySeesTheAlongTrackDispersion) {
  using P = MidcoursePattern;
  const Table1Row& a = SmallMarsRow(0.5, P::kAlongV);
  // The slope with theta_n = 90 deg is far below the seed's 0.93 ...
  EXPECT_LT(a.slope, 0.3);
  // ... and the Monte Carlo agrees: its slope's standard error with 300 samples is about
  // scatter / (sigma_D sqrt(n)) = 39 / (107 x 17) = 0.02; 0.07 is 3.3 of them.
  EXPECT_NEAR(a.slope_mc, a.slope, 0.07);
  // D perpendicular to V recovers the seed's 0.93 within 10 % ...
  EXPECT_NEAR(a.slope_perp_v, 0.93, 0.093);
  // ... at theta = 90 deg + cos(delta_n) asin(h / (r V)) (the angle between r and -V), ...
  const MarsApproachConfig cfg = SmallMarsConfig();
  const Vector6d x = BuildMarsApproachNominal(cfg).StateBefore(0.5 * c::kSecondsPerDay);
  const double h = x.head<3>().cross(x.tail<3>()).norm();
  const double off = std::asin(h / (x.head<3>().norm() * x.tail<3>().norm()));
  EXPECT_NEAR(std::cos((a.theta_perp_v_deg) * c::kDegToRad),
              -std::cos(cfg.delta_n_deg * c::kDegToRad) * std::sin(off), 1e-9);
  // ... where eq. (5) needs the range: the subtended-angle sigma_r makes the row > 2 x 6.2 km.
  EXPECT_GT(a.measurement_perp_v_km, 2.0 * 6.2);
  // At 2.2 days cos(gamma) is 4x smaller and theta_n = 90 deg gives the seed's 0.93 (10 %).
  EXPECT_NEAR(SmallMarsRow(2.2, P::kAlongV).slope, 0.93, 0.093);
}

// Sun as a third body (dynamics.sun_third_body): the nominal is the periapsis state propagated
// back with the Sun, W uses that flow's STM (variational equations), the Monte Carlo the same
// dynamics. Oracles: the Monte Carlo slope (no STM) for pattern B, where the regression is tight
// (scatter / sigma r_p < 0.06, standard error < 0.5 % with 100 samples; nonlinearity gave 1.2 %
// two-body): 5 %; and the two-body rows, which the Sun changes little over the 10 days (the
// tidal gradient mu_S / d^3 ~ 1.4e-14 s^-2 times (10 days)^2 ~ 1e-2 of the STM: 10 %).
TEST(MarsApproachTablesTest, SunAsThirdBody) {
  MarsApproachConfig cfg = SmallMarsConfig(100);
  cfg.sun_third_body = true;
  const MarsApproachResults sun = RunMarsApproach(cfg);
  ASSERT_EQ(sun.table1.size(), SmallMarsResults().table1.size());
  for (std::size_t i = 0; i < sun.table1.size(); ++i) {
    const Table1Row& s = sun.table1[i];
    const Table1Row& t = SmallMarsResults().table1[i];
    EXPECT_TRUE(std::isfinite(s.total_km) && std::isfinite(s.scatter_mc_km));
    EXPECT_NEAR(s.measurement_km, t.measurement_km, 0.1 * t.measurement_km) << i;
    EXPECT_NEAR(s.sigma_rp_uncorrected_km, t.sigma_rp_uncorrected_km,
                0.1 * t.sigma_rp_uncorrected_km)
        << i;
    if (s.pattern == MidcoursePattern::kNormalV) {
      EXPECT_NEAR(s.slope_mc, s.slope, 0.05 * s.slope) << i;
    }
  }
}

// The cut-off row's eq. (3) sensitivity against the r_p gradient along the lambda = 90 deg
// impulse (independent route: dr_p/dDeltaV = grad_v r_p . u). 1e-3 relative: the eq. (3)
// central difference over +/-1 km carries the curvature of Delta V(r_p) (~1e-4).
TEST(MarsApproachTablesTest, CutoffSensitivityMatchesGradient) {
  const MarsApproachNominal n = BuildMarsApproachNominal(SmallMarsConfig());
  for (double tp : {2.2, 0.5}) {
    const Vector6d x = n.StateBefore(tp * c::kSecondsPerDay);
    const Vector3d u = models::ImpulseDirection(x, c::kPi / 2);
    const double drp_ddv = PeriapsisRadiusGradient(x, n.mu).tail<3>().dot(u);  // km per km/s
    const double dv_per_km = SmallMarsRow(tp, MidcoursePattern::kAlongV).dv_per_km_mps / 1000.0;
    EXPECT_NEAR(1.0 / drp_ddv, dv_per_km, 1e-3 * dv_per_km) << tp;
  }
}

// --- Qualitative findings of the seed ---

TEST(MarsApproachTablesTest, QualitativeFindings) {
  const auto& sw = SmallMarsResults().sweeps;
  ASSERT_EQ(sw.size(), 2u);
  const PatternSweeps& a = sw[0];
  const PatternSweeps& b = sw[1];
  // theta_n ~ 90 deg is best. Pattern A: within 2 deg (ours is the direction perpendicular to
  // V, ~1.6 deg from perpendicular to r_n at 1 day). Pattern B: the total is flat over 70-110
  // deg (its minimum is sampling noise), so 90 deg must lie inside the allowable range.
  EXPECT_NEAR(a.rp_theta_range.best_deg, 90.0, 2.0);
  EXPECT_LE(b.rp_theta_range.lo_deg, 90.0);
  EXPECT_GE(b.rp_theta_range.hi_deg, 90.0);
  // The usable delta_n range is much wider for pattern B.
  EXPECT_GT(b.rp_delta_range.hi_deg - b.rp_delta_range.lo_deg,
            1.5 * (a.rp_delta_range.hi_deg - a.rp_delta_range.lo_deg));
  // ... and so is the usable theta_n range.
  EXPECT_GT(b.rp_theta_range.hi_deg - b.rp_theta_range.lo_deg,
            3.0 * (a.rp_theta_range.hi_deg - a.rp_theta_range.lo_deg));
  // Plane control needs delta_n ~ 90 deg: best within 2 deg for B (where the scatter matters);
  // for A (almost no plane scatter, error = measurement) 90 deg is inside the allowable range.
  EXPECT_NEAR(b.i_delta_range.best_deg, 90.0, 2.0);
  EXPECT_LE(a.i_delta_range.lo_deg, 90.0);
  EXPECT_GE(a.i_delta_range.hi_deg, 90.0);
  // Pattern B's plane range is narrow (the seed: 88 to 92 in theta_n, ~90 in delta_n).
  EXPECT_LT(b.i_delta_range.hi_deg - b.i_delta_range.lo_deg, 10.0);
}
}  // namespace
}  // namespace lincov
