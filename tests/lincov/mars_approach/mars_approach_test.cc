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
#include "tests/lincov/mars_approach/mars_approach_test_util.h"
#include "tests/models/low_precision_ephemeris.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

namespace c = constants;
using testing::SmallMarsConfig;
using testing::SmallMarsResults;
using testing::SmallMarsRow;

// --- Configuration ---

TEST(MarsApproachConfigTest, LoadsTheSeedFileWithItsValues) {
  const MarsApproachConfig cfg = LoadMarsApproachConfig(testing::kMarsConfig);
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

// --- Figures 7, 8, 13, 18 ---

const std::vector<reports::Figure>& Figures() {
  static const std::vector<reports::Figure> figs =
      MakeMarsApproachFigures(SmallMarsConfig(), SmallMarsResults());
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
  const MarsApproachConfig cfg = SmallMarsConfig();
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
  const MarsApproachConfig cfg = SmallMarsConfig();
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
  const MarsApproachConfig cfg = SmallMarsConfig();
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
  const MarsApproachConfig cfg = SmallMarsConfig();
  const MarsApproachNominal n = BuildMarsApproachNominal(cfg);
  const MarsApproachResults& res = SmallMarsResults();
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
  const MarsApproachConfig cfg = SmallMarsConfig(50);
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
  const int status = testing::RunScenario(testing::kMarsConfig, {"monte_carlo.samples=50"},
                                          (dir / "report").string(), 1, json_path);
  ASSERT_EQ(status, 0);
  std::ifstream in(json_path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NEAR(j.at("v_inf_kms").get<double>(), SmallMarsResults().nominal.v_inf_kms, 1e-12);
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
    const Table1Row& r = SmallMarsRow(row.at("t_p_days").get<double>(), p);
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
  EXPECT_EQ(testing::RunScenario(testing::kMarsConfig, {"guidance.theta_n_deg=200"}, ""), 2);
  std::filesystem::remove_all(dir);
}
}  // namespace
}  // namespace lincov
