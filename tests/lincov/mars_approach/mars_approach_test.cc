#include "lincov/mars_approach/mars_approach.h"
#include "tests/scenario_runner.h"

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
#include "tests/models/low_precision_ephemeris.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

namespace c = constants;
constexpr char kConfig[] = "configs/hamer1972.yaml";

/// The seed's config with fewer Monte Carlo samples (the linear rows do not depend on them).
MarsApproachConfig SmallConfig(int samples = 300) {
  MarsApproachConfig cfg = LoadMarsApproachConfig(kConfig);
  cfg.samples = samples;
  return cfg;
}

const MarsApproachResults& Results() {
  static const MarsApproachResults res = RunMarsApproach(SmallConfig());
  return res;
}

const Table1Row& Row(double tp, MidcoursePattern p) {
  for (const auto& r : Results().table1) {
    if (std::abs(r.t_p_days - tp) < 1e-9 && r.pattern == p) return r;
  }
  throw std::logic_error("no row");
}

// --- Configuration ---

TEST(MarsApproachConfigTest, LoadsTheSeedFileWithItsValues) {
  const MarsApproachConfig cfg = LoadMarsApproachConfig(kConfig);
  EXPECT_EQ(cfg.mars_radius_km, 3388.0);
  EXPECT_EQ(cfg.periapsis_altitude_km, 1000.0);
  EXPECT_EQ(cfg.t_p_days, (std::vector<double>{2.2, 0.5}));
  EXPECT_EQ(cfg.sun_out_of_plane_deg, 54.73);
  EXPECT_EQ(cfg.orientation_source, "transfer");
}

TEST(MarsApproachConfigTest, OneLineErrorsWithPositions) {
  auto message = [](const std::string& text, std::vector<std::string> ov = {}) {
    try {
      LoadMarsApproachConfigFromString(text, "f.yaml", ov);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("scenario: mars_approach\nguidance:\n  theta_deg: 90\n"),
            "f.yaml:3:3: guidance.theta_deg: unknown key 'theta_deg' (did you mean "
            "'theta_n_deg'?)");
  EXPECT_EQ(message("scenario: mars_approach\nmidcourse:\n  dv_sigma_mps: -2\n"),
            "f.yaml:3:17: midcourse.dv_sigma_mps: expected a number >= 0 m/s, found -2 m/s");
  EXPECT_EQ(message("scenario: lunar_return\n"),
            "f.yaml:1:11: scenario: expected a scenario, one of mars_approach, found "
            "'lunar_return'");
  EXPECT_EQ(message("scenario: mars_approach\n", {"guidance.lambda_deg=abc"}),
            "--set guidance.lambda_deg: expected a number in [-180, 180] deg, found 'abc'");
  EXPECT_EQ(message("scenario: mars_approach\nguidance:\n  t_p_days: [2.2, 12]\n"),
            "f.yaml:3:19: guidance.t_p_days[1]: expected a time before periapsis < "
            "midcourse.days_before_periapsis (10 days), found 12 days");
  EXPECT_NE(message("scenario: mars_approach\n", {"nosuch.key=1"}).find("unknown key 'nosuch'"),
            std::string::npos);
  // An override takes effect.
  const MarsApproachConfig cfg =
      LoadMarsApproachConfigFromString("scenario: mars_approach\n", "f.yaml",
                                       {"monte_carlo.samples=123", "guidance.t_p_days=[1, 2]"});
  EXPECT_EQ(cfg.samples, 123);
  EXPECT_EQ(cfg.t_p_days, (std::vector<double>{1, 2}));
}

// --- Ephemeris addition ---

// Independent oracles (no ERFA): the heliocentric Earth is minus Meeus's low-accuracy geometric
// Sun (tests/models/low_precision_ephemeris.h: 24 arcsec and 6e-5 au at worst over 1965-1971;
// bounds 1 arcmin and 1e-4 au as in ephemeris_test); Mars from Standish's approximate Keplerian
// elements for 1800-2050 (JPL "Approximate Positions of the Planets", Table 1, J2000 ecliptic;
// errors for Mars up to ~1 arcmin heliocentric), bound 3 arcmin; and Mars between perihelion 1.381
// and aphelion 1.666 AU. (The former check, eraEpv00 against -SunStateErfa, compared one ERFA call
// with itself.) A frame error in PlanetHeliocentricErfa (ecliptic axes, as eraPlan94 is not) moves
// Mars by degrees.
TEST(MarsApproachTest, PlanetHeliocentricErfa) {
  const double t = models::UtcIsoToTdbSeconds("1971-11-14T00:00:00");
  const auto angle_arcmin = [](const Vector3d& a, const Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b)) / c::kDegToRad * 60.0;
  };
  const models::BodyState earth = models::PlanetHeliocentricErfa(3, t);
  const Vector3d earth_meeus = -lincov::testing::LowPrecisionSun(t);
  EXPECT_LT(angle_arcmin(earth.r, earth_meeus), 1.0);
  EXPECT_NEAR(earth.r.norm() / c::kAuKm, earth_meeus.norm() / c::kAuKm, 1e-4);

  // Standish's elements: a (au), e, I, L, long. perihelion, long. node (deg), and rates per
  // Julian century.
  const double T = lincov::testing::meeus::Centuries(t);
  const double a = 1.52371034 + 0.00001847 * T;
  const double e = 0.09339410 + 0.00007882 * T;
  const double inc = (1.84969142 - 0.00813131 * T) * c::kDegToRad;
  const double mean_lon = (-4.55343205 + 19140.30268499 * T) * c::kDegToRad;
  const double peri = (-23.94362959 + 0.44441088 * T) * c::kDegToRad;
  const double node = (49.55953891 - 0.29257343 * T) * c::kDegToRad;
  const double m_anom = std::remainder(mean_lon - peri, 2.0 * c::kPi);
  double big_e = m_anom + e * std::sin(m_anom);
  for (int i = 0; i < 30; ++i) {  // Newton on Kepler's equation: converged to 1e-16 in < 6
    big_e -= (big_e - e * std::sin(big_e) - m_anom) / (1.0 - e * std::cos(big_e));
  }
  const Vector3d orbital(a * (std::cos(big_e) - e), a * std::sqrt(1 - e * e) * std::sin(big_e),
                         0.0);
  const Eigen::Matrix3d to_ecliptic =
      (Eigen::AngleAxisd(node, Vector3d::UnitZ()) * Eigen::AngleAxisd(inc, Vector3d::UnitX()) *
       Eigen::AngleAxisd(peri - node, Vector3d::UnitZ()))
          .toRotationMatrix();
  constexpr double kObliquityJ2000Arcsec = 84381.448;  // IAU 1976, J2000 (Standish's frame)
  const Vector3d mars_standish =
      Eigen::AngleAxisd(kObliquityJ2000Arcsec * lincov::testing::meeus::kArcsec,
                        Vector3d::UnitX()) *
      (to_ecliptic * orbital);
  const Vector3d mars = models::PlanetHeliocentricErfa(4, t).r;
  std::printf("Earth vs Meeus %.2f arcmin, Mars vs Standish %.2f arcmin\n",
              angle_arcmin(earth.r, earth_meeus), angle_arcmin(mars, mars_standish));
  EXPECT_LT(angle_arcmin(mars, mars_standish), 3.0);
  const double r_mars = mars.norm() / c::kAuKm;
  EXPECT_NEAR(r_mars, mars_standish.norm(), 1e-3);
  EXPECT_GT(r_mars, 1.38);
  EXPECT_LT(r_mars, 1.67);
  EXPECT_THROW(models::PlanetHeliocentricErfa(9, t), std::invalid_argument);
}

// --- The nominal approach ---

// V_inf is such that the hyperbola is at the SOI radius 2.2 days before periapsis: checked with
// the conic utilities of models/kepler.h (independent of the closed-form time used to solve).
// 1e-6 relative: the V_inf root is closed to 1e-15, the propagator to ~1e-12.
TEST(MarsApproachTest, NominalHyperbolaMeetsTheSeedsGeometry) {
  const MarsApproachConfig cfg = SmallConfig();
  const MarsApproachNominal n = BuildMarsApproachNominal(cfg);
  const Vector6d x_soi = n.StateBefore(2.2 * c::kSecondsPerDay);
  EXPECT_NEAR(x_soi.head<3>().norm(), 570000.0, 1e-6 * 570000.0);
  EXPECT_NEAR(models::TimeToPeriapsis(x_soi, n.mu), 2.2 * c::kSecondsPerDay, 1e-3);
  EXPECT_NEAR(models::PerigeeRadius(x_soi, n.mu), 4388.0, 1e-6);
  // The Sun 54.73 deg out of the orbit plane (Fig. 12), the asymptote along the incoming V.
  const Vector3d h = x_soi.head<3>().cross(x_soi.tail<3>()).normalized();
  EXPECT_NEAR(std::asin(h.dot(n.sun_hat)) * c::kRadToDeg, 54.73, 1e-9);
  const Vector6d x_far = n.StateBefore(300.0 * c::kSecondsPerDay);
  EXPECT_GT(x_far.tail<3>().normalized().dot(n.asymptote_hat), std::cos(0.5 * c::kDegToRad));
  EXPECT_NEAR(n.v_inf_kms, 2.9, 0.1);  // the SOI is ~190 000 s from periapsis at ~3 km/s
}

// The vehicle-Earth range of eqs. (1)-(2) at days_from_earth after departure, on the escape
// hyperbola from the parking orbit's periapsis, against an independent two-body propagation
// (models::PropagateLagrange, Kepler's equation by its own solver) from that periapsis: from the
// seed's 5 days down to a second and to 1e-9 days (86 us, where the old bracket above the
// periapsis no longer bracketed the root and Boost's solver stopped the run). Tolerance: the
// root is closed to 1e-12 relative, the oracle's Kepler solve to ~1e-12.
TEST(MarsApproachTest, RangeDeterminationRangeHoldsDownToMomentsAfterDeparture) {
  MarsApproachConfig cfg = SmallConfig();
  const MarsApproachNominal n = BuildMarsApproachNominal(cfg);
  const double rp = c::kRadiusEarth + cfg.parking_altitude_km;
  const double vp =
      std::sqrt(n.v_inf_departure_kms * n.v_inf_departure_kms + 2.0 * c::kGmEarth / rp);
  Vector6d x_p;
  x_p << rp, 0.0, 0.0, 0.0, vp, 0.0;
  for (const double days : {5.0, 0.5, 1.0 / c::kSecondsPerDay, 1e-9}) {
    cfg.days_from_earth = days;
    const RangeDetermination rd = MakeRangeDetermination(cfg, n);
    const double want =
        models::PropagateLagrange(x_p, days * c::kSecondsPerDay, c::kGmEarth).head<3>().norm();
    EXPECT_NEAR(rd.r_e_km, want, 1e-11 * want) << days << " days";
    EXPECT_TRUE(std::isfinite(rd.sigma_b_moon_km)) << days << " days";
  }
}

// --- Linear statistics ---

// The r_p gradient (Jet) against central differences of models::PerigeeRadius (steps 1e-3 km,
// 1e-6 km/s: truncation ~1e-9 relative).
TEST(MarsApproachTest, PeriapsisGradientMatchesFiniteDifferences) {
  const MarsApproachNominal n = BuildMarsApproachNominal(SmallConfig());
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
TEST(MarsApproachTest, LinearScatterEqualsSampledConditionalSigma) {
  const MarsApproachConfig cfg = SmallConfig();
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

// The midcourse velocity covariance's exact moments against samples of e u(eps_in, eps_out)
// drawn here (N = 200000: relative standard error of a second moment ~ sqrt(2/N) ~ 0.3 %; the
// small out-of-plane term has a kurtosis ~ 9 from the product e sin(eps), so 4 % there).
TEST(MarsApproachTest, MidcourseCovarianceMatchesSamples) {
  const MarsApproachNominal n = BuildMarsApproachNominal(SmallConfig());
  const Vector6d x = n.StateBefore(10.0 * c::kSecondsPerDay);
  const Vector3d v = x.tail<3>().normalized();
  const Vector3d h = x.head<3>().cross(x.tail<3>()).normalized();
  const Vector3d nn = v.cross(h);
  const double s_dv = 2e-3, s_in = 1.8 * c::kDegToRad, s_out = 0.7 * c::kDegToRad;
  const Matrix3d w = MidcourseVelocityCovariance(x, MidcoursePattern::kAlongV, s_dv, s_in, s_out);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  Matrix3d sample = Matrix3d::Zero();
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) {
    const double e = s_dv * normal(rng), ei = s_in * normal(rng), eo = s_out * normal(rng);
    const Vector3d u = std::cos(eo) * (std::cos(ei) * v + std::sin(ei) * nn) + std::sin(eo) * h;
    sample += e * e * u * u.transpose() / kN;
  }
  EXPECT_NEAR(v.dot(w * v), v.dot(sample * v), 0.015 * v.dot(w * v));
  EXPECT_NEAR(nn.dot(w * nn), nn.dot(sample * nn), 0.04 * nn.dot(w * nn));
  EXPECT_NEAR(h.dot(w * h), h.dot(sample * h), 0.04 * h.dot(w * h));
}

// --- Table I against the seed ---

// Issue 9 acceptance: the measurement and cut-off rows within 10 % of the seed's Table I where
// the physics is the same (sigma_D = r sigma_theta with the seed's own range, and the eq. (3)
// sensitivity). The pattern A measurement at 0.5 day is NOT within 10 % (1.6 vs 6.2 km): the
// sigma_D agrees (below) but our regression slope dr_p/dD is 0.23, not the seed's 0.93, because
// the 2 m/s error along V gives a ~600 s arrival-time error whose projection on D is
// uncorrelated with r_p (see the report notes); that row is checked for its mechanism instead.
TEST(MarsApproachTest, TableIMeasurementAndCutoffRows) {
  using P = MidcoursePattern;
  EXPECT_NEAR(Row(2.2, P::kAlongV).measurement_km, 26.0, 2.6);
  EXPECT_NEAR(Row(2.2, P::kNormalV).measurement_km, 29.5, 2.95);
  EXPECT_NEAR(Row(0.5, P::kNormalV).measurement_km, 6.0, 0.6);
  EXPECT_NEAR(Row(2.2, P::kAlongV).cutoff_km, 17.0, 1.7);
  EXPECT_NEAR(Row(0.5, P::kAlongV).cutoff_km, 4.0, 0.4);
  // sigma_D at 0.5 day against the seed's own (6.2 km / 0.93): the range 0.5 day out agrees.
  EXPECT_NEAR(Row(0.5, P::kAlongV).sigma_d_km, 6.2 / 0.93, 0.1 * 6.2 / 0.93);
  // Eq. (7): sigma_D = r sigma_theta at theta_n = 90 deg.
  EXPECT_NEAR(Row(2.2, P::kAlongV).sigma_d_km, 570000.0 * 10.0 * c::kArcsecToRad, 1e-6);
  // The mechanism of the 0.5-day pattern-A difference: a large along-track (range) dispersion
  // for A (> 1000 km), small for B (the seed: < 100 km at the SOI).
  EXPECT_GT(Row(0.5, P::kAlongV).sigma_r_along_km, 1000.0);
  EXPECT_LT(Row(2.2, P::kNormalV).sigma_r_along_km, 100.0);
  // Pattern B's slope matches the seed's 1.06 ... 0.90 within 10 %.
  EXPECT_NEAR(Row(2.2, P::kNormalV).slope, 1.06, 0.106);
  EXPECT_NEAR(Row(0.5, P::kNormalV).slope, 0.90, 0.09);
  // Linear and Monte Carlo agree where the dispersions are small (pattern A, 2.2 days): the MC
  // sigma of 300 samples has ~4 % standard error and the dynamics are nearly linear there: 20 %.
  EXPECT_NEAR(Row(2.2, P::kAlongV).scatter_mc_km, Row(2.2, P::kAlongV).scatter_km,
              0.2 * Row(2.2, P::kAlongV).scatter_km);
  // Totals are root sums of squares of the rows.
  const Table1Row& r = Row(0.5, P::kNormalV);
  EXPECT_NEAR(r.total_km,
              std::sqrt(r.measurement_km * r.measurement_km + r.scatter_km * r.scatter_km +
                        r.cutoff_km * r.cutoff_km),
              1e-9);
}

// Why pattern A's 0.5-day measurement row is ~1.6 km, not the seed's 6.2 km (= 0.93 r
// sigma_theta): with D perpendicular to r_n (the seed's theta_n = 90 deg) the along-track
// dispersion enters D through cos(gamma) = h / (r V). The oracles: the Monte Carlo slope through
// trajectories propagated numerically (not through W), and the geometry of the nominal state.
TEST(MarsApproachTest, PatternAAtHalfDaySeesTheAlongTrackDispersion) {
  using P = MidcoursePattern;
  const Table1Row& a = Row(0.5, P::kAlongV);
  // The slope with theta_n = 90 deg is far below the seed's 0.93 ...
  EXPECT_LT(a.slope, 0.3);
  // ... and the Monte Carlo agrees: its slope's standard error with 300 samples is about
  // scatter / (sigma_D sqrt(n)) = 39 / (107 x 17) = 0.02; 0.07 is 3.3 of them.
  EXPECT_NEAR(a.slope_mc, a.slope, 0.07);
  // D perpendicular to V recovers the seed's 0.93 within 10 % ...
  EXPECT_NEAR(a.slope_perp_v, 0.93, 0.093);
  // ... at theta = 90 deg + cos(delta_n) asin(h / (r V)) (the angle between r and -V), ...
  const MarsApproachConfig cfg = SmallConfig();
  const Vector6d x = BuildMarsApproachNominal(cfg).StateBefore(0.5 * c::kSecondsPerDay);
  const double h = x.head<3>().cross(x.tail<3>()).norm();
  const double off = std::asin(h / (x.head<3>().norm() * x.tail<3>().norm()));
  EXPECT_NEAR(std::cos((a.theta_perp_v_deg) * c::kDegToRad),
              -std::cos(cfg.delta_n_deg * c::kDegToRad) * std::sin(off), 1e-9);
  // ... where eq. (5) needs the range: the subtended-angle sigma_r makes the row > 2 x 6.2 km.
  EXPECT_GT(a.measurement_perp_v_km, 2.0 * 6.2);
  // At 2.2 days cos(gamma) is 4x smaller and theta_n = 90 deg gives the seed's 0.93 (10 %).
  EXPECT_NEAR(Row(2.2, P::kAlongV).slope, 0.93, 0.093);
}

// Sun as a third body (dynamics.sun_third_body): the nominal is the periapsis state propagated
// back with the Sun, W uses that flow's STM (variational equations), the Monte Carlo the same
// dynamics. Oracles: the Monte Carlo slope (no STM) for pattern B, where the regression is tight
// (scatter / sigma r_p < 0.06, standard error < 0.5 % with 100 samples; nonlinearity gave 1.2 %
// two-body): 5 %; and the two-body rows, which the Sun changes little over the 10 days (the
// tidal gradient mu_S / d^3 ~ 1.4e-14 s^-2 times (10 days)^2 ~ 1e-2 of the STM: 10 %).
TEST(MarsApproachTest, SunAsThirdBody) {
  MarsApproachConfig cfg = SmallConfig(100);
  cfg.sun_third_body = true;
  const MarsApproachResults sun = RunMarsApproach(cfg);
  ASSERT_EQ(sun.table1.size(), Results().table1.size());
  for (std::size_t i = 0; i < sun.table1.size(); ++i) {
    const Table1Row& s = sun.table1[i];
    const Table1Row& t = Results().table1[i];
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
TEST(MarsApproachTest, CutoffSensitivityMatchesGradient) {
  const MarsApproachNominal n = BuildMarsApproachNominal(SmallConfig());
  for (double tp : {2.2, 0.5}) {
    const Vector6d x = n.StateBefore(tp * c::kSecondsPerDay);
    const Vector3d u = models::ImpulseDirection(x, c::kPi / 2);
    const double drp_ddv = PeriapsisRadiusGradient(x, n.mu).tail<3>().dot(u);  // km per km/s
    const double dv_per_km = Row(tp, MidcoursePattern::kAlongV).dv_per_km_mps / 1000.0;
    EXPECT_NEAR(1.0 / drp_ddv, dv_per_km, 1e-3 * dv_per_km) << tp;
  }
}

// --- Qualitative findings of the seed ---

TEST(MarsApproachTest, QualitativeFindings) {
  const auto& sw = Results().sweeps;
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

// --- Figures 7, 8, 13, 18 ---

const std::vector<reports::Figure>& Figures() {
  static const std::vector<reports::Figure> figs =
      MakeMarsApproachFigures(SmallConfig(), Results());
  return figs;
}

const reports::Figure& FigureNamed(const std::string& name) {
  for (const auto& f : Figures()) {
    if (f.name == name) return f;
  }
  throw std::logic_error("no figure " + name);
}

/// Every series non-empty, of the expected length, finite; labelled axes with units; the title
/// cites the seed's figure.
void ExpectWellFormed(const reports::Figure& f, const std::vector<std::size_t>& lengths,
                      const std::string& seed_figure) {
  EXPECT_NO_THROW(f.Validate()) << f.name;
  EXPECT_NE(f.title.find(seed_figure), std::string::npos) << f.title;
  EXPECT_FALSE(f.x.label.empty() || f.x.unit.empty() || f.y.label.empty() || f.y.unit.empty())
      << f.name;
  ASSERT_EQ(f.series.size(), lengths.size()) << f.name;
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    EXPECT_EQ(f.series[i].x.size(), lengths[i]) << f.name << " series " << i;
    ASSERT_EQ(f.series[i].y.size(), f.series[i].x.size()) << f.name << " series " << i;
    for (std::size_t k = 0; k < f.series[i].x.size(); ++k) {
      ASSERT_TRUE(std::isfinite(f.series[i].x[k]) && std::isfinite(f.series[i].y[k]))
          << f.name << " series " << i << " point " << k;
    }
  }
}

/// Least squares through points, written here (not lincov's FitLine): slope, residual sigma
/// (n - 2 dof), the value at x = 0, and standard errors from the points themselves. The errors
/// are heteroscedasticity-consistent (White's HC0: sum (w_i r_i)^2 for an estimate sum w_i y_i)
/// because the Monte Carlo residuals and D share the Delta V magnitude error e (pattern A: the
/// along-track part of the residual and the cross-track part of D both scale with e), so the
/// textbook resid / sqrt(Sxx) understates them. The relative standard error of the residual
/// sigma is sqrt((kurtosis - 1) / n) / 2 with the residuals' own kurtosis (products of Gaussian
/// errors are far from kurtosis 3).
struct TestFit {
  double slope, resid, at_zero, slope_se, at_zero_se, resid_rel_se;
};
TestFit FitPoints(const reports::Series& s) {
  const std::size_t m = s.x.size();
  const double n = static_cast<double>(m);
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < m; ++i) mx += s.x[i] / n, my += s.y[i] / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < m; ++i) {
    sxx += (s.x[i] - mx) * (s.x[i] - mx);
    sxy += (s.x[i] - mx) * (s.y[i] - my);
  }
  TestFit f{};
  f.slope = sxy / sxx;
  f.at_zero = my - f.slope * mx;
  double ss = 0, s4 = 0, v_slope = 0, v_zero = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double r = s.y[i] - f.at_zero - f.slope * s.x[i];
    ss += r * r;
    s4 += r * r * r * r;
    const double w_slope = (s.x[i] - mx) / sxx;
    const double w_zero = 1.0 / n - mx * w_slope;
    v_slope += w_slope * w_slope * r * r;
    v_zero += w_zero * w_zero * r * r;
  }
  f.resid = std::sqrt(ss / (n - 2));
  f.slope_se = std::sqrt(v_slope);
  f.at_zero_se = std::sqrt(v_zero);
  const double kurtosis = (s4 / n) / ((ss / n) * (ss / n));
  f.resid_rel_se = 0.5 * std::sqrt((kurtosis - 1.0) / n);
  return f;
}

/// Slope of a two-point line series.
double LineSlope(const reports::Series& s) {
  return (s.y.back() - s.y.front()) / (s.x.back() - s.x.front());
}

/// Linear theory (independent of the Monte Carlo's numerical propagation): Cov(y, D) / Var(D)
/// and the conditional sigma from W (Kepler STM) for y = g . dx, D = l . dr at t_before.
ConditionalFit LinearAt(MidcoursePattern p, double t_before, const Vector3d& l, const Vector6d& g) {
  const MarsApproachConfig cfg = SmallConfig();
  const MarsApproachNominal n = BuildMarsApproachNominal(cfg);
  Vector6d a = Vector6d::Zero();
  a.head<3>() = l;
  return ConditionalLinearFit(a, g, FinalMidcourseDispersion(n, cfg, p, t_before));
}

/// Gradient of the flight-path angle (deg per km, km/s) by central differences of
/// models::FlightPathAngle (steps 1e-2 km, 1e-6 km/s: truncation ~ (h / r)^2 ~ 1e-15 relative on
/// the position part; rounding ~ 1e-16 x 90 deg / 1e-2 km ~ 1e-12 deg/km, 1e-8 of the 2e-4
/// deg/km slope).
Vector6d GammaGradientDeg(const Vector6d& x) {
  Eigen::VectorXd h(6);
  h << 1e-2, 1e-2, 1e-2, 1e-6, 1e-6, 1e-6;
  const Eigen::MatrixXd j = lincov::testing::CentralDifferenceJacobian(
      [](const Eigen::VectorXd& y) {
        Eigen::VectorXd out(1);
        out(0) = models::FlightPathAngle(Vector6d(y)) * c::kRadToDeg;
        return out;
      },
      Eigen::VectorXd(x), h);
  return j.row(0).transpose();
}

/// Allowance for the second-order mean of gamma over the dispersion, deg: the largest term is
/// 0.5 d2gamma/ds2 sigma_s^2 ~ cos(gamma) (sigma_s / r)^2 rad = 0.03 x (1700 km / 2.5e5 km)^2 =
/// 1.4e-6 rad = 8e-5 deg for pattern A's along-track sigma_s at 1 day; 2.5x that.
constexpr double kGammaBiasDeg = 2e-4;

// Figs. 7 and 8 (pattern A, T_p = 1 day): gamma against D perpendicular to r_n and rotated 2 deg.
// Oracles: (1) the drawn line is the least-squares line of the drawn points (fit written here;
// 1e-9: rounding); (2) its slope and the points' scatter against the linear theory (W from the
// flow's variational STM, gamma's gradient by central differences), where the Monte Carlo
// propagates each trajectory numerically: the slope within 4 of its standard errors (from the
// points) plus 1 % for second-order terms (D / r ~ 2e-3: D up to 400 km at r = 2.5e5 km), the
// scatter within 4 standard errors plus 3 % (the quadratic terms ~1.5e-4 deg add in quadrature to
// ~1e-3 deg: ~1.5 %, doubled); (3) the line at D = 0 is the nominal gamma of the two-body relation
// cos(gamma) = r_p v_p / (r V), V^2 = V_inf^2 + 2 mu / r, within 4 standard errors plus the
// second-order mean kGammaBiasDeg; (4) the seed's finding: Fig. 7 is the "good", Fig. 8 the
// "poor" correlation (scatter ratio > 5; the linear theory gives 13).
TEST(MarsApproachFiguresTest, Fig7And8GammaVsD) {
  const MarsApproachConfig cfg = SmallConfig();
  const MarsApproachNominal n = BuildMarsApproachNominal(cfg);
  const double tb = cfg.sweep_t_p_days * c::kSecondsPerDay;
  const Vector6d x = n.StateBefore(tb);
  const Vector6d g = GammaGradientDeg(x);
  double scatter[2] = {0, 0};
  for (int which = 0; which < 2; ++which) {
    const reports::Figure& f =
        FigureNamed(which == 0 ? "fig7_gamma_vs_D" : "fig8_gamma_vs_D_rotated");
    ExpectWellFormed(f, {static_cast<std::size_t>(cfg.samples), 2u},
                     which == 0 ? "Fig. 7" : "Fig. 8");
    const TestFit fit = FitPoints(f.series[0]);
    EXPECT_NEAR(LineSlope(f.series[1]), fit.slope, 1e-9 * std::abs(fit.slope)) << f.name;
    const double theta = c::kPi / 2 + (which == 0 ? 0.0 : kFig8RotationDeg * c::kDegToRad);
    const ConditionalFit lin =
        LinearAt(MidcoursePattern::kAlongV, tb, models::DeviationDirection(x, theta, 0.0), g);
    EXPECT_NEAR(fit.slope, lin.slope, 4.0 * fit.slope_se + 0.01 * std::abs(lin.slope)) << f.name;
    EXPECT_NEAR(fit.resid, lin.scatter, (4.0 * fit.resid_rel_se + 0.03) * lin.scatter) << f.name;
    scatter[which] = fit.resid;
    // The line at D = 0 is the nominal flight-path angle.
    const double r = x.head<3>().norm();
    const double v = std::sqrt(n.v_inf_kms * n.v_inf_kms + 2.0 * n.mu / r);
    const double v_p = std::sqrt(n.v_inf_kms * n.v_inf_kms + 2.0 * n.mu / n.rp_km);
    const double gamma_n = -std::acos(n.rp_km * v_p / (r * v)) * c::kRadToDeg;  // approaching
    EXPECT_NEAR(fit.at_zero, gamma_n, 4.0 * fit.at_zero_se + kGammaBiasDeg) << f.name;
  }
  EXPECT_GT(scatter[1], 5.0 * scatter[0]);
}

// Fig. 13: dr_p against D (theta_n = 90, delta_n = 0) at each measurement time, one point series
// and one fitted line per time. Oracles: each line is the least-squares line of its points (1e-9),
// and its slope agrees with the linear theory at that time (W, Jet gradient of r_p; the Monte
// Carlo propagates numerically) within 4 standard errors from the points plus 2 % for the
// nonlinearity of r_p(D) over pattern B's +/- 5000 km (the two-body Sun-off comparison above
// found 1.2 %). For pattern B the slopes are the seed's "about 1.06 to 0.90" (10 %) at the
// Table I times 2.2 and 0.5 days.
TEST(MarsApproachFiguresTest, Fig13DeviationAtSeveralTimes) {
  const MarsApproachConfig cfg = SmallConfig();
  const MarsApproachNominal n = BuildMarsApproachNominal(cfg);
  const std::vector<double> times = {2.2, 1.0, 0.5};  // t_p_days and sweep.t_p_days, decreasing
  for (MidcoursePattern p : {MidcoursePattern::kAlongV, MidcoursePattern::kNormalV}) {
    const reports::Figure& f = FigureNamed(std::string("fig13_rp_vs_D_times_") + PatternName(p));
    std::vector<std::size_t> lengths(times.size(), static_cast<std::size_t>(cfg.samples));
    lengths.resize(2 * times.size(), 2u);
    ExpectWellFormed(f, lengths, "Fig. 13");
    for (std::size_t j = 0; j < times.size(); ++j) {
      const TestFit fit = FitPoints(f.series[j]);
      const reports::Series& line = f.series[times.size() + j];
      EXPECT_NEAR(LineSlope(line), fit.slope, 1e-9 * std::abs(fit.slope));
      const double tb = times[j] * c::kSecondsPerDay;
      const Vector6d x = n.StateBefore(tb);
      const ConditionalFit lin = LinearAt(p, tb, models::DeviationDirection(x, c::kPi / 2, 0.0),
                                          PeriapsisRadiusGradient(x, n.mu));
      EXPECT_NEAR(fit.slope, lin.slope, 4.0 * fit.slope_se + 0.02 * std::abs(lin.slope))
          << PatternName(p) << " T_p " << times[j];
    }
    if (p == MidcoursePattern::kNormalV) {
      EXPECT_NEAR(LineSlope(f.series[3]), 1.06, 0.106);  // T_p = 2.2 days
      EXPECT_NEAR(LineSlope(f.series[5]), 0.90, 0.09);   // T_p = 0.5 day
    }
  }
}

/// Range on the nominal hyperbola t_before seconds before periapsis, from the hyperbolic Kepler
/// equation t = sqrt(-a^3/mu) (e sinh F - F), r = a (1 - e cosh F), solved here by bisection
/// (independent of the run's universal-variable propagator).
double RangeBeforePeriapsis(double t_before, double rp, double v_inf, double mu) {
  const double a = -mu / (v_inf * v_inf), e = 1.0 - rp / a;
  const double mean = t_before / std::sqrt(-a * a * a / mu);
  double lo = 0.0, hi = std::asinh(mean / e) + 1.0;  // e sinh F - F < mean at lo, > at hi
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (e * std::sinh(mid) - mid < mean ? lo : hi) = mid;
  }
  return a * (1.0 - e * std::cosh(0.5 * (lo + hi)));
}

// Fig. 18: Delta V_pc vs time to periapsis. Oracles: (1) each nominal curve is 2 V sin(phi/2)
// with V from vis-viva at the range solved here from Kepler's equation (1e-9 relative: bisection
// to rounding, the run's propagator ~1e-12); (2) the Monte Carlo RMS at the sweep time (1 day) is
// the plane table's RMS Delta V_pc (another loop of the run; rounding); (3) two-body, every
// perturbed orbit plane is fixed, so the RMS tilt is the same at every time (1e-6: RKF78 at
// rel_tol 1e-12 over 10 days) and the RMS Delta V_pc scales as the nominal speed (the samples'
// speeds differ from it by |dV| / V ~ mu dr / (r V)^2 < 1e-3: 2e-3); (4) the RMS tilt equals the
// exact two-body tilt of the same samples' midcourse velocity errors (kPlaneTiltRelTol). The
// linear theory (tr(J W J^T)) is not
// an oracle for pattern B: its 2 m/s normal to V changes |h| by ~20 % (r x dv ~ 2.5e6 km x 2e-3
// km/s against h ~ 2.4e4 km^2/s), and phi ~ |dv_h| r / |h_a| is convex in |h_a|.
/// Relative agreement of the propagated and the exact two-body plane tilt: RKF78 at rel_tol 1e-12
/// keeps h to ~1e-11 relative over 10 days; the tilt (~3e-3 rad) is a difference of unit normals,
/// so its relative error is ~1e-11 / 3e-3 ~ 3e-9; 1e-8 is 3x that.
constexpr double kPlaneTiltRelTol = 1e-8;

TEST(MarsApproachFiguresTest, Fig18PlaneChangeDeltaV) {
  const MarsApproachConfig cfg = SmallConfig();
  const MarsApproachNominal n = BuildMarsApproachNominal(cfg);
  const MarsApproachResults& res = Results();
  const std::size_t n_phi = res.fig18_phi_deg.size();
  const std::size_t n_t = res.fig6_t_days.size();
  ASSERT_GE(n_phi, 1u);
  std::vector<std::size_t> lengths(n_phi, n_t);
  lengths.push_back(3u);  // Monte Carlo RMS at 2.2, 1, 0.5 days, patterns A and B
  lengths.push_back(3u);
  const reports::Figure& f = FigureNamed("fig18_plane_change_dv");
  ExpectWellFormed(f, lengths, "Fig. 18");
  for (std::size_t i = 0; i < n_phi; ++i) {
    for (std::size_t k = 0; k < n_t; ++k) {
      const double t = f.series[i].x[k] * c::kSecondsPerDay;
      const double r = RangeBeforePeriapsis(t, n.rp_km, n.v_inf_kms, n.mu);
      const double v = std::sqrt(n.v_inf_kms * n.v_inf_kms + 2.0 * n.mu / r);
      const double dv = 2.0 * v * std::sin(0.5 * res.fig18_phi_deg[i] * c::kDegToRad) * 1000.0;
      EXPECT_NEAR(f.series[i].y[k], dv, 1e-9 * dv) << i << " " << k;
    }
  }
  for (int pi = 0; pi < 2; ++pi) {
    const reports::Series& mc = f.series[n_phi + pi];
    const auto& pc = res.plane_change_at_times[pi];
    ASSERT_EQ(pc.size(), 3u);
    EXPECT_NEAR(mc.y[1], res.plane[pi].dv_pc_rms_mps, 1e-12 * mc.y[1]);  // T_p = 1 day
    const MidcoursePattern p = pi == 0 ? MidcoursePattern::kAlongV : MidcoursePattern::kNormalV;
    for (std::size_t j = 0; j < pc.size(); ++j) {
      EXPECT_NEAR(pc[j].rms_tilt_deg, pc[0].rms_tilt_deg, 1e-6 * pc[0].rms_tilt_deg);
      const double tb = mc.x[j] * c::kSecondsPerDay;
      const Vector6d x = n.StateBefore(tb);
      const double v_ratio =
          x.tail<3>().norm() / n.StateBefore(mc.x[0] * c::kSecondsPerDay).tail<3>().norm();
      EXPECT_NEAR(mc.y[j] / mc.y[0], v_ratio, 2e-3);
    }
    // Two-body the plane of each trajectory is the plane of its midcourse state, so the tilt is
    // exact from the midcourse velocity error alone: redraw the run's errors (MidcourseErrorSample,
    // the draw RunMarsApproach uses) and take the angle between r x (v + dv) and r x v at
    // midcourse.
    const Vector6d x_mc = n.StateBefore(cfg.midcourse_days_before_periapsis * c::kSecondsPerDay);
    const Vector3d r_mc = x_mc.head<3>(), v_mc = x_mc.tail<3>();
    const Vector3d v_hat = v_mc.normalized(), h_hat = r_mc.cross(v_mc).normalized();
    const Vector3d n_hat = v_hat.cross(h_hat);
    const Vector3d along = p == MidcoursePattern::kAlongV ? v_hat : n_hat;
    const Vector3d across = p == MidcoursePattern::kAlongV ? n_hat : v_hat;
    double m2 = 0;
    for (int k = 0; k < cfg.samples; ++k) {
      const Vector3d dv = MidcourseErrorSample(cfg, pi, k, along, across, h_hat);
      const Vector3d ha = r_mc.cross(v_mc + dv).normalized();
      const double phi = std::atan2(ha.cross(h_hat).norm(), ha.dot(h_hat));
      m2 += phi * phi / cfg.samples;
    }
    const double rms = std::sqrt(m2) * c::kRadToDeg;
    for (const PlaneChangeAtTime& q : pc) {
      EXPECT_NEAR(q.rms_tilt_deg, rms, kPlaneTiltRelTol * rms)
          << PatternName(p) << " T_p " << q.t_p_days;
    }
  }
}

// The figures are a function of the config alone: two runs give byte-identical plot data.
TEST(MarsApproachFiguresTest, FiguresAreDeterministic) {
  const MarsApproachConfig cfg = SmallConfig(50);
  const std::vector<reports::Figure> a = MakeMarsApproachFigures(cfg, RunMarsApproach(cfg));
  const std::vector<reports::Figure> b = MakeMarsApproachFigures(cfg, RunMarsApproach(cfg));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].title, b[i].title);
    EXPECT_EQ(reports::GnuplotData(a[i]), reports::GnuplotData(b[i])) << a[i].name;
  }
}

// --- The command ---

TEST(MarsApproachTest, CommandWritesReportAndJson) {
  const auto dir = std::filesystem::temp_directory_path() / "lincov_mars_approach_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string json_path = (dir / "out.json").string();
  const int status = testing::RunScenario(kConfig, {"monte_carlo.samples=50"},
                                          (dir / "report").string(), 1, json_path);
  ASSERT_EQ(status, 0);
  std::ifstream in(json_path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NEAR(j.at("v_inf_kms").get<double>(), Results().nominal.v_inf_kms, 1e-12);
  ASSERT_EQ(j.at("table1").size(), 4u);
  for (const auto& row : j.at("table1")) {
    for (const char* key : {"t_p_days", "pattern", "measurement_km", "scatter_km", "scatter_mc_km",
                            "cutoff_km", "total_km"}) {
      EXPECT_TRUE(row.contains(key)) << key;
    }
    // The linear rows do not depend on the Monte Carlo: the JSON equals the run's values.
    const MidcoursePattern p = row.at("pattern").get<std::string>() == "A"
                                   ? MidcoursePattern::kAlongV
                                   : MidcoursePattern::kNormalV;
    const Table1Row& r = Row(row.at("t_p_days").get<double>(), p);
    EXPECT_EQ(row.at("measurement_km").get<double>(), r.measurement_km);
    EXPECT_EQ(row.at("cutoff_km").get<double>(), r.cutoff_km);
    EXPECT_EQ(row.at("total_km").get<double>(), r.total_km);
  }
  EXPECT_EQ(j.at("sun_third_body").get<bool>(), false);
  EXPECT_TRUE(std::filesystem::exists(dir / "report" / "tables.md"));
  EXPECT_TRUE(std::filesystem::exists(dir / "report" / "tables.csv"));
  if (reports::GnuplotAvailable()) {
    for (const char* name : {"fig7_gamma_vs_D", "fig8_gamma_vs_D_rotated", "fig13_rp_vs_D_times_A",
                             "fig13_rp_vs_D_times_B", "fig18_plane_change_dv"}) {
      EXPECT_TRUE(
          std::filesystem::exists(dir / "report" / "figures" / (std::string(name) + ".svg")))
          << name;
    }
  }
  EXPECT_EQ(testing::RunScenario(kConfig, {"guidance.theta_n_deg=200"}, ""), 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lincov
