#include "lincov/mars_approach/mars_approach.h"

#include <ceres/jet.h>
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <random>
#include <stdexcept>

#include "lincov/sampling/psd_check.h"
#include "lincov/lunar_return/results_json.h"
#include "models/approach_guidance.h"
#include "models/constants.h"
#include "models/ephemeris.h"
#include "models/gravity.h"
#include "models/kepler.h"
#include "models/mars_dynamics.h"
#include "models/time_scales.h"
#include "reports/atomic_file.h"
#include "reports/figure.h"
#include "reports/table.h"
#include "transition/lambert.h"

namespace lincov {
namespace c = constants;
namespace {

using models::ApproachDeltaVEq3;
using models::DeviationDirection;

constexpr double kDay = c::kSecondsPerDay;
constexpr double kMpsPerKms = 1000.0;
/// ERFA planet numbers (eraPlan94): Earth, Mars.
constexpr int kErfaEarth = 3;
constexpr int kErfaMars = 4;
/// Mean obliquity of the ecliptic at J2000, IAU 2006 (84381.406 arcsec): the ecliptic pole in
/// GCRS axes is the reference normal of the prograde heliocentric transfer.
constexpr double kObliquityJ2000Rad = 84381.406 * c::kArcsecToRad;
/// V_inf bracket for the T(r_soi -> periapsis) = t_soi solve, km/s (any approach hyperbola).
constexpr double kVinfLoKms = 0.05, kVinfHiKms = 30.0;
/// Step of the eq. (3) central difference dDeltaV/dr_p, km: Delta V is linear in r_p to
/// ~1e-4 relative over +/- 1 km (seed: "ΔV is linearly related to periapsis radius").
constexpr double kRpStepKm = 1.0;
/// Figure 6 abscissae: time to periapsis, days.
constexpr double kFig6FirstDays = 0.1, kFig6LastDays = 3.0, kFig6StepDays = 0.05;
/// Figure 18 curves: plane changes, deg. They bracket the Monte Carlo's RMS plane tilts (0.15 deg
/// for pattern A, 0.22 deg for B with the seed's errors) so the points and the curves share the
/// plot.
constexpr double kFig18PlaneChangeDeg[] = {0.1, 0.2, 0.4};
/// Figure 3 abscissae: angle B, deg.
constexpr double kFig3FirstDeg = 2.0, kFig3LastDeg = 178.0, kFig3StepDeg = 1.0;
/// The delta_n sweep for plane control covers 90 +/- this, deg.
constexpr double kPlaneDeltaHalfWidthDeg = 45.0;
/// Sun table (dynamics.sun_third_body): node spacing, s (Hermite error ~1e-5 km, see
/// models/mars_dynamics.h), and the margin of its span beyond the flight, s.
constexpr double kSunTableStepS = 0.25 * kDay;
constexpr double kSunTableMarginS = kDay;
/// Velocity step of the central-difference STM with the Sun, km/s (1 cm/s): the flow's second
/// derivative cancels in the central difference; integration noise ~1e-12 x 2.5e6 km / 2e-5 km/s
/// ~ 1e-1 s on Phi2 entries of ~1e6 s, 1e-7 relative.
constexpr double kStmVelocityStepKms = 1e-5;

// Seed 003 Table I (km): rows measurement, scatter, cut-off, total; pattern A and (B) in
// parentheses; columns T_p = 2.2 and 0.5 days. Table II (deg). Printed beside our values.
struct SeedTable1 {
  double t_p_days, measurement_a, measurement_b, scatter_a, scatter_b, cutoff, total_a, total_b;
};
constexpr SeedTable1 kSeedTable1[] = {{2.2, 26.0, 29.5, 17.2, 2.0, 17.0, 35.5, 34.1},
                                      {0.5, 6.2, 6.0, 17.2, 2.0, 4.0, 18.7, 7.5}};
const char* const kSeedTable2[2][4] = {
    {"89.5 to 90.5", "±10", "89.8 to 90.2", "88 to 90, -88 to -90"},
    {"70 to 110", "±60", "88 to 92", "89.8 to 90, -89.8 to -90"}};

// --- Conic quantities as templates (Jet for exact gradients) ---

template <typename T>
T PeriapsisRadiusT(const Eigen::Matrix<T, 6, 1>& x, double mu) {
  const Eigen::Matrix<T, 3, 1> r = x.template head<3>(), v = x.template tail<3>();
  const Eigen::Matrix<T, 3, 1> h = r.cross(v);
  const Eigen::Matrix<T, 3, 1> e_vec = v.cross(h) / mu - r / sqrt(r.squaredNorm());
  const T e = sqrt(e_vec.squaredNorm());
  return h.squaredNorm() / mu / (T(1.0) + e);
}

template <typename T>
T InclinationT(const Eigen::Matrix<T, 6, 1>& x) {
  const Eigen::Matrix<T, 3, 1> h = x.template head<3>().cross(x.template tail<3>());
  return atan2(sqrt(h(0) * h(0) + h(1) * h(1)), h(2));
}

using Jet6 = ceres::Jet<double, 6>;

Eigen::Matrix<Jet6, 6, 1> ToJet(const Vector6d& x) {
  Eigen::Matrix<Jet6, 6, 1> xj;
  for (int i = 0; i < 6; ++i) xj(i) = Jet6(x(i), i);
  return xj;
}

/// Gradient (1x6 as a column) of r_p (km per km, km/s) at x.
Vector6d RpGradient(const Vector6d& x, double mu) { return PeriapsisRadiusT(ToJet(x), mu).v; }
/// Gradient of the inclination (rad per km, km/s).
Vector6d InclinationGradient(const Vector6d& x) { return InclinationT(ToJet(x)).v; }

double TimeFromRadiusToPeriapsis(double r, double rp, double v_inf, double mu) {
  const double a = -mu / (v_inf * v_inf);
  const double e = 1.0 - rp / a;
  const double cosh_f = (1.0 - r / a) / e;
  const double f = std::acosh(cosh_f);
  return std::sqrt(-a * a * a / mu) * (e * std::sinh(f) - f);
}

Vector3d RaDec(double ra_deg, double dec_deg) {
  const double ra = ra_deg * c::kDegToRad, dec = dec_deg * c::kDegToRad;
  return Vector3d(std::cos(dec) * std::cos(ra), std::cos(dec) * std::sin(ra), std::sin(dec));
}

Vector3d EclipticPole() {
  return Vector3d(0.0, -std::sin(kObliquityJ2000Rad), std::cos(kObliquityJ2000Rad));
}

using Linear = ConditionalFit;
Linear LinearStats(const Vector6d& a, const Vector6d& g, const Matrix6d& w) {
  return ConditionalLinearFit(a, g, w);
}

/// Least-squares line y = c0 + k D through the samples; returns k and the residual sigma
/// (n - 2 degrees of freedom).
std::pair<double, double> FitLine(const std::vector<double>& d, const std::vector<double>& y) {
  const std::size_t n = d.size();
  double md = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) md += d[i], my += y[i];
  md /= n;
  my /= n;
  double sdd = 0, sdy = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sdd += (d[i] - md) * (d[i] - md);
    sdy += (d[i] - md) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  const double k = sdy / sdd;
  const double rss = std::max(0.0, syy - k * sdy);
  return {k, std::sqrt(rss / static_cast<double>(n - 2))};
}

double DvPerKm(const Vector6d& x, double lambda, double rp, double mu) {
  const double plus = ApproachDeltaVEq3(x, lambda, rp + kRpStepKm, mu).lesser;
  const double minus = ApproachDeltaVEq3(x, lambda, rp - kRpStepKm, mu).lesser;
  return std::abs(plus - minus) / (2.0 * kRpStepKm);  // km/s per km
}

/// Residual sigma about the least-squares parabola y = c0 + c1 D + c2 D^2 (n - 3 degrees of
/// freedom): the seed's lines were "faired through the data points", i.e. not necessarily
/// straight; the curvature of r_p(D) for large dispersions (pattern B) is not scatter.
double QuadraticResidual(const std::vector<double>& d, const std::vector<double>& y) {
  const std::size_t n = d.size();
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  double scale = 0;
  for (double v : d) scale = std::max(scale, std::abs(v));
  if (scale == 0) scale = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = d[i] / scale;
    a(i, 0) = 1;
    a(i, 1) = u;
    a(i, 2) = u * u;
    b(i) = y[i];
  }
  const Eigen::VectorXd coef = a.colPivHouseholderQr().solve(b);
  return std::sqrt((a * coef - b).squaredNorm() / static_cast<double>(n - 3));
}

/// One sample's state at each evaluation time.
struct SampleStates {
  std::vector<Vector6d> x;  // per evaluation time
};

AllowableRange FindRange(const std::vector<DirectionSweepPoint>& pts, bool theta_axis,
                         double factor) {
  AllowableRange r;
  std::size_t best = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (pts[i].total_mc_km < pts[best].total_mc_km) best = i;
  }
  auto axis = [&](std::size_t i) { return theta_axis ? pts[i].theta_n_deg : pts[i].delta_n_deg; };
  const double limit = factor * pts[best].total_mc_km;
  std::size_t lo = best, hi = best;
  while (lo > 0 && pts[lo - 1].total_mc_km <= limit) --lo;
  while (hi + 1 < pts.size() && pts[hi + 1].total_mc_km <= limit) ++hi;
  r.lo_deg = axis(lo);
  r.hi_deg = axis(hi);
  r.best_deg = axis(best);
  r.best_error = pts[best].total_mc_km;
  return r;
}

}  // namespace

ConditionalFit ConditionalLinearFit(const Vector6d& a, const Vector6d& g, const Matrix6d& w) {
  const double var_d = a.dot(w * a), cov = g.dot(w * a), var_y = g.dot(w * g);
  ConditionalFit l;
  l.slope = cov / var_d;
  l.scatter = std::sqrt(std::max(0.0, var_y - cov * cov / var_d));
  l.sigma_y = std::sqrt(var_y);
  return l;
}

Vector6d PeriapsisRadiusGradient(const Vector6d& x, double mu) { return RpGradient(x, mu); }

Matrix6d FinalMidcourseDispersion(const MarsApproachNominal& nom, const MarsApproachConfig& cfg,
                                  MidcoursePattern pattern, double t_before) {
  const double t_mc = cfg.midcourse_days_before_periapsis * kDay;
  const Vector6d x_mc = nom.StateBefore(t_mc);
  Matrix6d w0 = Matrix6d::Zero();
  w0.bottomRightCorner<3, 3>() = MidcourseVelocityCovariance(
      x_mc, pattern, cfg.dv_sigma_mps / kMpsPerKms, cfg.pointing_in_plane_sigma_deg * c::kDegToRad,
      cfg.pointing_out_of_plane_sigma_deg * c::kDegToRad);
  const Matrix6d phi = models::KeplerStm(x_mc, t_mc - t_before, nom.mu);
  Matrix6d w = Symmetrize(phi * w0 * phi.transpose());
  RequirePsd(
      w, fmt::format("W at T_p = {:.3f} days (pattern {})", t_before / kDay, PatternName(pattern)));
  return w;
}

const char* PatternName(MidcoursePattern p) { return p == MidcoursePattern::kAlongV ? "A" : "B"; }

Vector6d MarsApproachNominal::StateBefore(double t_before_s) const {
  return models::PropagateKepler(x_periapsis, -t_before_s, mu);
}

MarsApproachNominal BuildMarsApproachNominal(const MarsApproachConfig& cfg) {
  MarsApproachNominal n;
  n.mu = c::kGmMars;
  n.rp_km = cfg.mars_radius_km + cfg.periapsis_altitude_km;
  const double t_soi = cfg.t_soi_days * kDay;
  auto f = [&](double v) {
    return TimeFromRadiusToPeriapsis(cfg.soi_radius_km, n.rp_km, v, n.mu) - t_soi;
  };
  if (!(f(kVinfLoKms) > 0.0 && f(kVinfHiKms) < 0.0)) {
    throw std::invalid_argument(fmt::format(
        "approach: no V_inf in [{}, {}] km/s reaches periapsis {:g} km from {:g} km in {:g} days",
        kVinfLoKms, kVinfHiKms, n.rp_km, cfg.soi_radius_km, cfg.t_soi_days));
  }
  std::uintmax_t iters = 200;
  const auto root = boost::math::tools::toms748_solve(
      f, kVinfLoKms, kVinfHiKms,
      [](double a, double b) { return std::abs(b - a) <= 1e-15 * std::abs(b); }, iters);
  n.v_inf_kms = 0.5 * (root.first + root.second);

  n.t_periapsis = models::UtcIsoToTdbSeconds(cfg.arrival_utc);
  const Vector3d pole = EclipticPole();
  if (cfg.orientation_source == "transfer") {
    n.t_departure = models::UtcIsoToTdbSeconds(cfg.departure_utc);
    const models::BodyState earth = models::PlanetHeliocentricErfa(kErfaEarth, n.t_departure);
    const models::BodyState mars = models::PlanetHeliocentricErfa(kErfaMars, n.t_periapsis);
    const transition::LambertSolution s =
        transition::SolveLambert(earth.r, mars.r, n.t_periapsis - n.t_departure, c::kGmSun, pole);
    n.v1_helio = s.v1;
    n.v_inf_departure_kms = (s.v1 - earth.v).norm();
    n.v_inf_departure_hat = (s.v1 - earth.v).normalized();
    n.v_inf_arrival_lambert_kms = (s.v2 - mars.v).norm();
    n.asymptote_hat = (s.v2 - mars.v).normalized();
    n.sun_hat = -mars.r.normalized();
  } else {
    n.asymptote_hat = RaDec(cfg.asymptote_ra_deg, cfg.asymptote_dec_deg);
    n.sun_hat = RaDec(cfg.sun_ra_deg, cfg.sun_dec_deg);
  }
  // Orbit normal h perpendicular to the asymptote with h . sun = sin(sun_out_of_plane).
  const Vector3d s_hat = n.asymptote_hat;
  const Vector3d sun_perp = n.sun_hat - n.sun_hat.dot(s_hat) * s_hat;
  const double m = sun_perp.norm();
  const double target = std::sin(cfg.sun_out_of_plane_deg * c::kDegToRad);
  if (!(std::abs(target) <= m)) {
    throw std::invalid_argument(fmt::format(
        "orientation: the Sun is {:.2f} deg from the approach asymptote; it cannot be {:.2f} deg "
        "out of a plane containing the asymptote",
        std::acos(std::clamp(n.sun_hat.dot(s_hat), -1.0, 1.0)) * c::kRadToDeg,
        cfg.sun_out_of_plane_deg));
  }
  const Vector3d e1 = sun_perp / m, e2 = s_hat.cross(e1);
  const double psi = std::acos(target / m);
  const Vector3d h_a = std::cos(psi) * e1 + std::sin(psi) * e2;
  const Vector3d h_b = std::cos(psi) * e1 - std::sin(psi) * e2;
  const Vector3d h_hat = h_a.dot(pole) >= h_b.dot(pole) ? h_a : h_b;  // the more prograde
  n.sun_out_of_plane_rad = std::asin(std::clamp(h_hat.dot(n.sun_hat), -1.0, 1.0));

  const double e = 1.0 + n.rp_km * n.v_inf_kms * n.v_inf_kms / n.mu;
  const double nu_inf = std::acos(-1.0 / e);
  const Vector3d p_hat = Eigen::AngleAxisd(nu_inf, h_hat) * Vector3d(-s_hat);
  const Vector3d q_hat = h_hat.cross(p_hat);
  const double v_p = std::sqrt(n.v_inf_kms * n.v_inf_kms + 2.0 * n.mu / n.rp_km);
  n.x_periapsis << n.rp_km * p_hat, v_p * q_hat;
  return n;
}

Matrix3d MidcourseVelocityCovariance(const Vector6d& x, MidcoursePattern pattern, double sigma_dv,
                                     double sigma_in, double sigma_out) {
  const Vector3d v_hat = x.tail<3>().normalized();
  const Vector3d h_hat = x.head<3>().cross(x.tail<3>()).normalized();
  const Vector3d n_hat = v_hat.cross(h_hat);
  const Vector3d d = pattern == MidcoursePattern::kAlongV ? v_hat : n_hat;
  const Vector3d p = pattern == MidcoursePattern::kAlongV ? n_hat : v_hat;
  auto cos2 = [](double s) { return 0.5 * (1.0 + std::exp(-2.0 * s * s)); };
  auto sin2 = [](double s) { return 0.5 * (1.0 - std::exp(-2.0 * s * s)); };
  const double s2 = sigma_dv * sigma_dv;
  return s2 * (cos2(sigma_out) * cos2(sigma_in) * d * d.transpose() +
               cos2(sigma_out) * sin2(sigma_in) * p * p.transpose() +
               sin2(sigma_out) * h_hat * h_hat.transpose());
}

Vector3d MidcourseErrorSample(const MarsApproachConfig& cfg, int p, int k, const Vector3d& along,
                              const Vector3d& across, const Vector3d& normal) {
  std::seed_seq seq{static_cast<std::uint32_t>(cfg.seed & 0xffffffffu),
                    static_cast<std::uint32_t>(cfg.seed >> 32), static_cast<std::uint32_t>(p),
                    static_cast<std::uint32_t>(k)};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> normal01(0.0, 1.0);
  const double e = normal01(rng) * cfg.dv_sigma_mps / kMpsPerKms;
  const double ei = normal01(rng) * cfg.pointing_in_plane_sigma_deg * c::kDegToRad;
  const double eo = normal01(rng) * cfg.pointing_out_of_plane_sigma_deg * c::kDegToRad;
  const Vector3d u =
      std::cos(eo) * (std::cos(ei) * along + std::sin(ei) * across) + std::sin(eo) * normal;
  return e * u;
}

MarsApproachResults RunMarsApproach(const MarsApproachConfig& cfg) {
  MarsApproachResults res;
  res.nominal = BuildMarsApproachNominal(cfg);
  const MarsApproachNominal& nom = res.nominal;
  const double mu = nom.mu;
  const double t_mc = cfg.midcourse_days_before_periapsis * kDay;  // before periapsis
  // Dynamics: Mars two-body, or with the Sun as a third body (dynamics.sun_third_body). With the
  // Sun the nominal is the seed's periapsis state propagated back with the Sun (so its periapsis
  // is the seed's), the Monte Carlo runs with the Sun, and W uses the STM of that flow (central
  // differences); r_p, eq. (3) and D stay the two-body (osculating) quantities at T_p as in the
  // seed's procedure.
  std::shared_ptr<const models::SunFromMarsTable> sun_table;
  if (cfg.sun_third_body) {
    sun_table = std::make_shared<const models::SunFromMarsTable>(
        nom.t_periapsis - t_mc - kSunTableMarginS, nom.t_periapsis + kSunTableMarginS,
        kSunTableStepS);
  }
  const models::MarsApproachDynamics dyn(mu, sun_table);
  // State at tb1 (s before periapsis) from x0 at tb0.
  auto flow = [&](double tb0, const Vector6d& x0, double tb1) {
    return dyn.Propagate(nom.t_periapsis - tb0, x0, nom.t_periapsis - tb1, cfg.rel_tol,
                         cfg.abs_tol);
  };
  auto nominal_at = [&](double tb) {
    return cfg.sun_third_body ? flow(0.0, nom.x_periapsis, tb) : nom.StateBefore(tb);
  };
  const Vector6d x_mc = nominal_at(t_mc);
  // The frame of the midcourse errors (along V, in-plane and out-of-plane): V at midcourse and
  // the nominal approach plane. Two-body the osculating plane at midcourse is that plane; with
  // the Sun it is not (at 2.5e6 km, b / r = 0.2 deg, while the Sun turns V by ~0.6 deg), so the
  // plane is taken at periapsis: x_frame = [V x h_p; V] has V and that plane's normal h_p.
  const Vector3d h_p = nom.x_periapsis.head<3>().cross(nom.x_periapsis.tail<3>()).normalized();
  Vector6d x_frame = x_mc;
  if (cfg.sun_third_body) x_frame.head<3>() = x_mc.tail<3>().cross(h_p);
  const double sigma_theta = cfg.sigma_theta_arcsec * c::kArcsecToRad;
  const double sigma_alpha = cfg.sigma_alpha_arcsec * c::kArcsecToRad;
  const double lambda = cfg.lambda_deg * c::kDegToRad;
  const double sigma_c = cfg.cutoff_sigma_mps / kMpsPerKms;

  // Evaluation times (s before periapsis), decreasing = forward in time.
  std::vector<double> eval = cfg.t_p_days;
  eval.push_back(cfg.sweep_t_p_days);
  for (double& t : eval) t *= kDay;
  std::sort(eval.begin(), eval.end(), std::greater<double>());
  eval.erase(std::unique(eval.begin(), eval.end()), eval.end());
  auto eval_index = [&](double t_days) {
    return static_cast<std::size_t>(
        std::find_if(eval.begin(), eval.end(),
                     [&](double t) { return std::abs(t - t_days * kDay) < 1e-6; }) -
        eval.begin());
  };

  const MidcoursePattern patterns[2] = {MidcoursePattern::kAlongV, MidcoursePattern::kNormalV};

  // Monte Carlo: each sample from its own stream (seed, pattern, index).
  std::vector<std::vector<SampleStates>> mc(2);
  for (int pi = 0; pi < 2; ++pi) {
    const Vector3d v_hat = x_frame.tail<3>().normalized();
    const Vector3d h_hat = x_frame.head<3>().cross(x_frame.tail<3>()).normalized();
    const Vector3d n_hat = v_hat.cross(h_hat);
    const Vector3d d = patterns[pi] == MidcoursePattern::kAlongV ? v_hat : n_hat;
    const Vector3d p = patterns[pi] == MidcoursePattern::kAlongV ? n_hat : v_hat;
    mc[pi].resize(cfg.samples);
    for (int k = 0; k < cfg.samples; ++k) {
      Vector6d x = x_mc;
      x.tail<3>() += MidcourseErrorSample(cfg, pi, k, d, p, h_hat);
      double t = t_mc;
      for (double tb : eval) {
        x = flow(t, x, tb);
        t = tb;
        mc[pi][k].x.push_back(x);
      }
    }
  }

  // Linear W at each evaluation time, per pattern.
  auto w_at = [&](int pi, double t_before) -> Matrix6d {
    if (!cfg.sun_third_body) return FinalMidcourseDispersion(nom, cfg, patterns[pi], t_before);
    // W = Phi W0 Phi^T with W0 = diag(0, W_v): only Phi's velocity columns (Phi2; Phi4) matter.
    Eigen::Matrix<double, 6, 3> phi_v;
    for (int i = 0; i < 3; ++i) {
      Vector6d dx = Vector6d::Zero();
      dx(3 + i) = kStmVelocityStepKms;
      phi_v.col(i) = (flow(t_mc, x_mc + dx, t_before) - flow(t_mc, x_mc - dx, t_before)) /
                     (2.0 * kStmVelocityStepKms);
    }
    const Matrix3d wv =
        MidcourseVelocityCovariance(x_frame, patterns[pi], cfg.dv_sigma_mps / kMpsPerKms,
                                    cfg.pointing_in_plane_sigma_deg * c::kDegToRad,
                                    cfg.pointing_out_of_plane_sigma_deg * c::kDegToRad);
    Matrix6d w = Symmetrize(phi_v * wv * phi_v.transpose());
    RequirePsd(w, fmt::format("W at T_p = {:.3f} days (pattern {}, with the Sun)", t_before / kDay,
                              PatternName(patterns[pi])));
    return w;
  };

  /// Linear and MC statistics of a quantity (rp or inclination) against D along l at eval j.
  struct Stats {
    Linear lin;
    double slope_mc, scatter_mc, scatter_mc_quadratic;
  };
  auto stats = [&](int pi, std::size_t j, const Vector6d& xn, const Matrix6d& w, const Vector3d& l,
                   bool inclination) {
    Vector6d a = Vector6d::Zero();
    a.head<3>() = l;
    const Vector6d g = inclination ? InclinationGradient(xn) : RpGradient(xn, mu);
    Stats s{LinearStats(a, g, w), 0, 0, 0};
    std::vector<double> dd(cfg.samples), yy(cfg.samples);
    const double y0 = inclination ? models::Inclination(xn) : PeriapsisRadiusT(xn, mu);
    for (int k = 0; k < cfg.samples; ++k) {
      const Vector6d& xa = mc[pi][k].x[j];
      dd[k] = models::DeviationFromPositions(l, xa.head<3>(), xn.head<3>());
      yy[k] = (inclination ? models::Inclination(xa) : PeriapsisRadiusT(xa, mu)) - y0;
    }
    std::tie(s.slope_mc, s.scatter_mc) = FitLine(dd, yy);
    s.scatter_mc_quadratic = QuadraticResidual(dd, yy);
    return s;
  };

  // --- Table I ---
  for (double tp : cfg.t_p_days) {
    const std::size_t j = eval_index(tp);
    const Vector6d xn = nominal_at(tp * kDay);
    const double r = xn.head<3>().norm();
    const double theta_n = cfg.theta_n_deg * c::kDegToRad;
    // The direction of D is built at the measurement time from the nominal line of sight and
    // orbit plane there, theta_n from the line of sight to Mars. The seed settles this: "The
    // results in table I apply to a deviation direction taken perpendicular to the nominal
    // range vector (theta_n = 90 deg)" (Approach-guidance accuracy), with figure 7's "the
    // deviation lies in the nominal orbital plane and is perpendicular to the nominal radius
    // vector" and Table II's 89.5-90.5 deg for pattern A.
    //
    // Why dr_p/dD is 0.23, not the seed's 0.93, for pattern A at T_p = 0.5 day (seed Table I:
    // 6.2 km = 0.93 x r sigma_theta, r = 137 700 km). A single angle at a fixed time cannot tell
    // an along-track (timing) error s from a cross-track one: D = l . dr picks up s (l . V_hat) =
    // s cos(gamma) for l perpendicular to r (gamma the flight-path angle; cos(gamma) = h / (r V)
    // = 0.056 at 0.5 day, 0.014 at 2.2 days). Pattern A's 2 m/s along V over 9.5 days gives
    // sigma_s = 1680 km, i.e. 94 km in D, against the 51 km cross-track part that carries r_p
    // (1.8 deg of 2 m/s); the regression slope is about 0.91 x 51^2 / (51^2 + 94^2) = 0.21 (0.234
    // from W with the correlations), and the Monte Carlo with the full dynamics agrees (0.234). A
    // slope >= 0.84 (6.2 km - 10 %) would need sigma_s cos(gamma) <= 0.3 x 51 km, i.e. an along-V
    // error <= 0.32 m/s, or a cross-track dispersion 6x ours (uncorrected sigma r_p ~ 290 km),
    // against the seed's "2 m/sec", "1.8 deg" and "Uncorrected values of dr_p in figures 9 and 10
    // are less than 200 km". A direction perpendicular to V instead (theta = 90 + 3.2 deg at 0.5
    // day) does give 0.91, the seed's value, but needs the range in D = r_n cos(theta_n) - r_a
    // cos(theta_a): eq. (5) with the subtended-angle sigma_r (339 km at 0.5 day) makes sigma_D 20
    // km (the seed's own "theta_n = 85 deg ... 28 km" example uses the same eq. (5) and slope
    // 0.93); the along-track ambiguity comes back through the range. At 2.2 days, where cos(gamma)
    // is 4x smaller, our 0.95 and 26.3 km match the seed's 0.93 and 26.0 km. So the seed's 6.2 km
    // does not follow from a consistent reading; we keep theta_n measured from the line of sight
    // and report the perpendicular-to-V direction beside it (Table I ingredients).
    const Vector3d l = DeviationDirection(xn, theta_n, cfg.delta_n_deg * c::kDegToRad);
    // The comparison direction: perpendicular to the nominal V in the plane of V and t_hat,
    // tilted delta_n out of the orbit plane like l.
    const Vector3d h_hat = xn.head<3>().cross(xn.tail<3>()).normalized();
    Vector3d n_v = xn.tail<3>().normalized().cross(h_hat);
    if (n_v.dot(DeviationDirection(xn, c::kPi / 2, 0.0)) < 0.0) n_v = -n_v;
    const double delta_n = cfg.delta_n_deg * c::kDegToRad;
    const Vector3d l_v = std::cos(delta_n) * n_v + std::sin(delta_n) * h_hat;
    const double theta_v = models::StarToBodyAngle(l_v, xn.head<3>());
    const double sigma_r =
        models::SigmaRangeSubtended(r, cfg.mars_radius_km, cfg.sigma_radius_km, sigma_alpha);
    const double sigma_d = models::SigmaDeviation(theta_n, r, sigma_r, sigma_theta);
    const double dv_per_km = DvPerKm(xn, lambda, nom.rp_km, mu);
    for (int pi = 0; pi < 2; ++pi) {
      const Matrix6d w = w_at(pi, tp * kDay);
      const Stats s = stats(pi, j, xn, w, l, false);
      Table1Row row;
      row.t_p_days = tp;
      row.pattern = patterns[pi];
      row.r_km = r;
      row.sigma_d_km = sigma_d;
      row.slope = s.lin.slope;
      row.slope_mc = s.slope_mc;
      row.measurement_km = std::abs(s.lin.slope) * sigma_d;
      {
        Vector6d a_v = Vector6d::Zero();
        a_v.head<3>() = l_v;
        const ConditionalFit fv = ConditionalLinearFit(a_v, RpGradient(xn, mu), w);
        row.theta_perp_v_deg = theta_v * c::kRadToDeg;
        row.slope_perp_v = fv.slope;
        row.scatter_perp_v_km = fv.scatter;
        row.measurement_perp_v_km =
            std::abs(fv.slope) * models::SigmaDeviation(theta_v, r, sigma_r, sigma_theta);
      }
      row.scatter_km = s.lin.scatter;
      row.scatter_mc_km = s.scatter_mc;
      row.scatter_mc_quadratic_km = s.scatter_mc_quadratic;
      row.cutoff_km = sigma_c / dv_per_km;
      row.total_km = std::sqrt(row.measurement_km * row.measurement_km +
                               row.scatter_km * row.scatter_km + row.cutoff_km * row.cutoff_km);
      row.total_mc_km =
          std::sqrt(row.measurement_km * row.measurement_km +
                    row.scatter_mc_km * row.scatter_mc_km + row.cutoff_km * row.cutoff_km);
      row.sigma_rp_uncorrected_km = s.lin.sigma_y;
      const Vector3d r_hat = xn.head<3>().normalized();
      row.sigma_r_along_km = std::sqrt(r_hat.dot(w.topLeftCorner<3, 3>() * r_hat));
      row.dv_per_km_mps = dv_per_km * kMpsPerKms;
      double ss = 0;
      for (int k = 0; k < cfg.samples; ++k) {
        const double dv = ApproachDeltaVEq3(mc[pi][k].x[j], lambda, nom.rp_km, mu).lesser;
        ss += dv * dv;
      }
      row.dv_rms_mps = std::sqrt(ss / cfg.samples) * kMpsPerKms;
      res.table1.push_back(row);
    }
  }

  // --- Sweeps (Table II) and plane control at the sweep time ---
  const std::size_t js = eval_index(cfg.sweep_t_p_days);
  const Vector6d xs = nominal_at(cfg.sweep_t_p_days * kDay);
  const double rs = xs.head<3>().norm();
  const double sigma_d_s = rs * sigma_theta;  // eq. (7); range taken as nominal (see notes)
  for (int pi = 0; pi < 2; ++pi) {
    const Matrix6d w = w_at(pi, cfg.sweep_t_p_days * kDay);
    PatternSweeps sw;
    sw.pattern = patterns[pi];
    auto point = [&](double th_deg, double de_deg, bool incl) {
      const double th = th_deg * c::kDegToRad;
      const Vector3d l = DeviationDirection(xs, th, de_deg * c::kDegToRad);
      const Stats s = stats(pi, js, xs, w, l, incl);
      const double unit = incl ? c::kRadToDeg : 1.0;
      DirectionSweepPoint p;
      p.theta_n_deg = th_deg;
      p.delta_n_deg = de_deg;
      p.slope = s.lin.slope * unit;
      p.scatter_km = s.lin.scatter * unit;
      p.scatter_mc_km = s.scatter_mc * unit;
      const double meas = std::abs(s.lin.slope) * unit * rs * std::sin(th) * sigma_theta;
      p.total_km = std::hypot(meas, p.scatter_km);
      p.total_mc_km = std::hypot(meas, p.scatter_mc_km);
      return p;
    };
    const double hw = cfg.theta_sweep_half_width_deg, ts = cfg.theta_sweep_step_deg;
    const int nt = static_cast<int>(std::round(2 * hw / ts));
    for (int i = 0; i <= nt; ++i) {
      const double th = 90.0 - hw + i * ts;
      sw.rp_theta.push_back(point(th, 0.0, false));
      sw.i_theta.push_back(point(th, 90.0, true));
    }
    sw.rp_theta_range = FindRange(sw.rp_theta, true, cfg.allowable_factor);
    sw.i_theta_range = FindRange(sw.i_theta, true, cfg.allowable_factor);
    // delta_n sweeps at the best theta_n of the theta_n sweep.
    const double ds = cfg.delta_sweep_step_deg;
    const int nd = static_cast<int>(std::round(180.0 / ds));
    for (int i = 0; i <= nd; ++i) {
      sw.rp_delta.push_back(point(sw.rp_theta_range.best_deg, -90.0 + i * ds, false));
    }
    const int np = static_cast<int>(std::round(2 * kPlaneDeltaHalfWidthDeg / ds));
    for (int i = 0; i <= np; ++i) {
      sw.i_delta.push_back(
          point(sw.i_theta_range.best_deg, 90.0 - kPlaneDeltaHalfWidthDeg + i * ds, true));
    }
    sw.rp_delta_range = FindRange(sw.rp_delta, false, cfg.allowable_factor);
    sw.i_delta_range = FindRange(sw.i_delta, false, cfg.allowable_factor);
    res.sweeps.push_back(sw);

    // Plane control, theta_n = delta_n = 90 deg.
    PlaneControl pc;
    pc.pattern = patterns[pi];
    const Vector3d l_plane = DeviationDirection(xs, c::kPi / 2, c::kPi / 2);
    const Stats si = stats(pi, js, xs, w, l_plane, true);
    pc.di_dD_deg_per_km = si.lin.slope * c::kRadToDeg;
    pc.scatter_i_deg = si.lin.scatter * c::kRadToDeg;
    pc.scatter_i_mc_deg = si.scatter_mc * c::kRadToDeg;
    pc.sigma_i_deg = std::hypot(pc.scatter_i_mc_deg, pc.di_dD_deg_per_km * sigma_d_s);
    pc.sigma_i_uncorrected_deg = si.lin.sigma_y * c::kRadToDeg;
    const Vector6d x_soi = nom.StateBefore(cfg.t_soi_days * kDay);
    const double xi_inf = std::asin(x_soi.tail<3>().normalized().z());
    pc.node_per_inclination_formula =
        models::NodeShiftPerInclination(models::Inclination(xs), xi_inf);
    // Regression of the node change on the inclination change, and the plane-change Delta V.
    double sii = 0, sni = 0, mi = 0, mn = 0, ssdv = 0;
    std::vector<double> di(cfg.samples), dn(cfg.samples);
    const Vector3d h_n = xs.head<3>().cross(xs.tail<3>()).normalized();
    for (int k = 0; k < cfg.samples; ++k) {
      const Vector6d& xa = mc[pi][k].x[js];
      di[k] = models::Inclination(xa) - models::Inclination(xs);
      dn[k] = std::remainder(models::NodeLongitude(xa) - models::NodeLongitude(xs), 2 * c::kPi);
      mi += di[k];
      mn += dn[k];
      const Vector3d h_a = xa.head<3>().cross(xa.tail<3>()).normalized();
      const double phi = std::atan2(h_a.cross(h_n).norm(), h_a.dot(h_n));
      const double dv = models::PlaneChangeDeltaV(xa.tail<3>().norm(), phi).dv;
      ssdv += dv * dv;
    }
    mi /= cfg.samples;
    mn /= cfg.samples;
    for (int k = 0; k < cfg.samples; ++k) {
      sii += (di[k] - mi) * (di[k] - mi);
      sni += (dn[k] - mn) * (di[k] - mi);
    }
    pc.node_per_inclination_regression = sni / sii;
    pc.dv_pc_rms_mps = std::sqrt(ssdv / cfg.samples) * kMpsPerKms;
    res.plane.push_back(pc);

    // Samples for the figures (Table I direction, the plane direction, and Figs. 7-8: in the
    // nominal plane perpendicular to r_n, and that rotated kFig8RotationDeg in the plane).
    std::vector<ScatterSample> pts;
    const Vector3d l_rp =
        DeviationDirection(xs, cfg.theta_n_deg * c::kDegToRad, cfg.delta_n_deg * c::kDegToRad);
    const Vector3d l_perp_r = DeviationDirection(xs, c::kPi / 2, 0.0);
    const Vector3d l_rotated =
        DeviationDirection(xs, c::kPi / 2 + kFig8RotationDeg * c::kDegToRad, 0.0);
    for (int k = 0; k < cfg.samples; ++k) {
      const Vector6d& xa = mc[pi][k].x[js];
      ScatterSample q;
      q.d_km = models::DeviationFromPositions(l_rp, xa.head<3>(), xs.head<3>());
      q.drp_km = PeriapsisRadiusT(xa, mu) - nom.rp_km;
      q.di_deg = (models::Inclination(xa) - models::Inclination(xs)) * c::kRadToDeg;
      q.d_plane_km = models::DeviationFromPositions(l_plane, xa.head<3>(), xs.head<3>());
      q.dv_eq3_mps = ApproachDeltaVEq3(xa, lambda, nom.rp_km, mu).lesser * kMpsPerKms;
      q.gamma_deg = models::FlightPathAngle(xa) * c::kRadToDeg;
      q.d_perp_r_km = models::DeviationFromPositions(l_perp_r, xa.head<3>(), xs.head<3>());
      q.d_rotated_km = models::DeviationFromPositions(l_rotated, xa.head<3>(), xs.head<3>());
      pts.push_back(q);
    }
    res.samples.push_back(std::move(pts));

    // Figs. 13 and 18 at every evaluation time: D perpendicular to r_n in the nominal plane
    // (theta_n = 90 deg, delta_n = 0, the seed's Fig. 13) against dr_p of the osculating conic,
    // and the plane change from the perturbed to the nominal orbit plane.
    std::vector<DeviationAtTime> by_time;
    std::vector<PlaneChangeAtTime> plane_by_time;
    for (std::size_t j = 0; j < eval.size(); ++j) {
      const Vector6d xn = nominal_at(eval[j]);
      const Vector3d l = DeviationDirection(xn, c::kPi / 2, 0.0);
      const Vector3d hn = xn.head<3>().cross(xn.tail<3>()).normalized();
      const double rp_n = PeriapsisRadiusT(xn, mu);
      DeviationAtTime dt;
      dt.t_p_days = eval[j] / kDay;
      double ss_tilt = 0, ss_dv = 0;
      for (int k = 0; k < cfg.samples; ++k) {
        const Vector6d& xa = mc[pi][k].x[j];
        dt.d_km.push_back(models::DeviationFromPositions(l, xa.head<3>(), xn.head<3>()));
        dt.drp_km.push_back(PeriapsisRadiusT(xa, mu) - rp_n);
        const Vector3d ha = xa.head<3>().cross(xa.tail<3>()).normalized();
        const double phi = std::atan2(ha.cross(hn).norm(), ha.dot(hn));
        const double dv = models::PlaneChangeDeltaV(xa.tail<3>().norm(), phi).dv;
        ss_tilt += phi * phi;
        ss_dv += dv * dv;
      }
      by_time.push_back(std::move(dt));
      plane_by_time.push_back({eval[j] / kDay, std::sqrt(ss_tilt / cfg.samples) * c::kRadToDeg,
                               std::sqrt(ss_dv / cfg.samples) * kMpsPerKms});
    }
    res.deviation_at_times.push_back(std::move(by_time));
    res.plane_change_at_times.push_back(std::move(plane_by_time));
  }

  // --- Figure 6 ---
  for (double t = kFig6FirstDays; t <= kFig6LastDays + 1e-9; t += kFig6StepDays) {
    res.fig6_t_days.push_back(t);
    res.fig6_dv_per_km_mps.push_back(DvPerKm(nom.StateBefore(t * kDay), lambda, nom.rp_km, mu) *
                                     kMpsPerKms);
  }

  // --- Figure 18: Delta V_pc on the nominal for fixed plane changes, on Fig. 6's time grid ---
  res.fig18_phi_deg.assign(std::begin(kFig18PlaneChangeDeg), std::end(kFig18PlaneChangeDeg));
  for (double phi_deg : res.fig18_phi_deg) {
    std::vector<double> dv;
    for (double t : res.fig6_t_days) {
      const double v = nom.StateBefore(t * kDay).tail<3>().norm();
      dv.push_back(models::PlaneChangeDeltaV(v, phi_deg * c::kDegToRad).dv * kMpsPerKms);
    }
    res.fig18_dv_pc_mps.push_back(std::move(dv));
  }

  // --- Range determination 5 days from Earth (transfer geometry) ---
  if (cfg.orientation_source == "transfer") {
    RangeDetermination& rd = res.range;
    const double rp_e = c::kRadiusEarth + cfg.parking_altitude_km;
    const double vinf = nom.v_inf_departure_kms;
    const double t_out = cfg.days_from_earth * kDay;
    auto g = [&](double r) {
      return TimeFromRadiusToPeriapsis(r, rp_e, vinf, c::kGmEarth) - t_out;
    };
    std::uintmax_t it = 200;
    const auto br = boost::math::tools::toms748_solve(
        g, rp_e * (1 + 1e-9), vinf * t_out * 10.0,
        [](double a, double b) { return std::abs(b - a) <= 1e-12 * b; }, it);
    rd.r_e_km = 0.5 * (br.first + br.second);
    const Vector3d r_e_vec = rd.r_e_km * nom.v_inf_departure_hat;  // along the asymptote
    const double t5 = nom.t_departure + t_out;
    const Vector3d moon = models::MoonStateErfa(t5).r;
    const Vector3d sun = models::SunStateErfa(t5).r;
    const double sa = cfg.sigma_a_arcsec * c::kArcsecToRad;
    const double sbc = cfg.sigma_bc_arcsec * c::kArcsecToRad;
    rd.r_em_km = moon.norm();
    const double b_moon =
        std::acos(std::clamp(r_e_vec.normalized().dot(moon.normalized()), -1.0, 1.0));
    const models::RangeTriangle tm = models::SolveRangeTriangle(rd.r_e_km, rd.r_em_km, b_moon);
    rd.b_moon_deg = b_moon * c::kRadToDeg;
    rd.a_moon_deg = tm.a * c::kRadToDeg;
    rd.c_moon_deg = tm.c * c::kRadToDeg;
    rd.sigma_b_moon_km = models::RangeSigmaMeasuringB(tm.a, b_moon, tm.r_b, rd.r_em_km, sa, sbc);
    rd.sigma_c_moon_km = models::RangeSigmaMeasuringC(tm.a, tm.c, rd.r_e_km, sa, sbc);
    const double b_sun =
        std::acos(std::clamp(r_e_vec.normalized().dot(sun.normalized()), -1.0, 1.0));
    const models::RangeTriangle ts = models::SolveRangeTriangle(rd.r_e_km, sun.norm(), b_sun);
    rd.a_sun_deg = ts.a * c::kRadToDeg;
    rd.b_sun_deg = b_sun * c::kRadToDeg;
    rd.c_sun_deg = ts.c * c::kRadToDeg;
    rd.sigma_b_sun_km = models::RangeSigmaMeasuringB(ts.a, b_sun, ts.r_b, sun.norm(), sa, sbc);
    rd.sigma_c_sun_km = models::RangeSigmaMeasuringC(ts.a, ts.c, rd.r_e_km, sa, sbc);
    for (double b = kFig3FirstDeg; b <= kFig3LastDeg + 1e-9; b += kFig3StepDeg) {
      const models::RangeTriangle t =
          models::SolveRangeTriangle(rd.r_e_km, rd.r_em_km, b * c::kDegToRad);
      rd.curve_b_deg.push_back(b);
      rd.curve_sigma_eq1_km.push_back(
          models::RangeSigmaMeasuringB(t.a, b * c::kDegToRad, t.r_b, rd.r_em_km, sa, sbc));
      rd.curve_sigma_eq2_km.push_back(models::RangeSigmaMeasuringC(t.a, t.c, rd.r_e_km, sa, sbc));
    }
  }
  return res;
}

// ------------------------------------------------------------------------------------------
// Reports

namespace {

using reports::Cell;
using reports::Column;
using reports::Table;

std::vector<Table> MakeTables(const MarsApproachConfig& cfg, const MarsApproachResults& res) {
  std::vector<Table> tables;
  const MarsApproachNominal& n = res.nominal;

  Table geo;
  geo.id = "approach";
  geo.title = "Nominal approach (seed 003: r_p 4388 km, T_p = 2.2 days at 570 000 km)";
  geo.stub_header = "Quantity";
  geo.columns = {{"Value", "", 4}};
  const double e = 1.0 + n.rp_km * n.v_inf_kms * n.v_inf_kms / n.mu;
  geo.AddRow("V_inf (derived), km/s", {n.v_inf_kms});
  geo.AddRow("periapsis radius, km", {n.rp_km});
  geo.AddRow("eccentricity", {e});
  geo.AddRow("periapsis speed, km/s", {n.x_periapsis.tail<3>().norm()});
  geo.AddRow("Sun out of orbit plane, deg", {n.sun_out_of_plane_rad * c::kRadToDeg});
  geo.AddRow("inclination to equator, deg", {models::Inclination(n.x_periapsis) * c::kRadToDeg});
  if (cfg.orientation_source == "transfer") {
    geo.AddRow("transfer: V_inf at Earth (Lambert), km/s", {n.v_inf_departure_kms});
    geo.AddRow("transfer: V_inf at Mars (Lambert, not used), km/s", {n.v_inf_arrival_lambert_kms});
    geo.AddRow("transfer: time of flight, days", {(n.t_periapsis - n.t_departure) / kDay});
  }
  geo.notes.push_back(fmt::format(
      "Orientation: {}; periapsis {} UTC. Dynamics: Mars (GM {} km^3/s^2){}.",
      cfg.orientation_source == "transfer" ? "asymptote of the Lambert transfer from " +
                                                 cfg.departure_utc + " UTC (eraEpv00, eraPlan94)"
                                           : std::string("explicit"),
      cfg.arrival_utc, n.mu,
      cfg.sun_third_body ? " and the Sun as a third body (eraPlan94, indirect term); the nominal "
                           "is the periapsis state propagated back with the Sun, the linear W "
                           "uses its STM, r_p and eq. (3) the osculating conic at T_p"
                         : " two-body; the Sun as a third body is off (dynamics.sun_third_body)"));
  tables.push_back(geo);

  Table t1;
  t1.id = "table1";
  t1.number = "I";
  t1.title = "Approach-guidance accuracy, sigma of r_p (km)";
  t1.stub_header = "Type of error";
  std::vector<double> tps = cfg.t_p_days;
  for (double tp : tps) {
    const std::string g = fmt::format("T_p = {:g} days", tp);
    for (const char* col : {"A", "B", "seed A", "seed (B)"})
      t1.columns.push_back({col, "km", 1, g});
  }
  auto seed_of = [&](double tp) -> const SeedTable1* {
    for (const auto& s : kSeedTable1) {
      if (std::abs(s.t_p_days - tp) < 1e-9) return &s;
    }
    return nullptr;
  };
  auto row_of = [&](double tp, MidcoursePattern p) -> const Table1Row& {
    for (const auto& r : res.table1) {
      if (r.t_p_days == tp && r.pattern == p) return r;
    }
    throw std::logic_error("table1 row missing");
  };
  auto add = [&](const std::string& label, double Table1Row::*m, double SeedTable1::*sa,
                 double SeedTable1::*sb) {
    std::vector<Cell> cells(4 * tps.size());  // missing (monostate) unless set
    for (std::size_t i = 0; i < tps.size(); ++i) {
      cells[4 * i].emplace<double>(row_of(tps[i], MidcoursePattern::kAlongV).*m);
      cells[4 * i + 1].emplace<double>(row_of(tps[i], MidcoursePattern::kNormalV).*m);
      const SeedTable1* s = seed_of(tps[i]);
      if (s && sa) cells[4 * i + 2].emplace<double>(s->*sa);
      if (s && sb) cells[4 * i + 3].emplace<double>(s->*sb);
    }
    t1.AddRow(label, std::move(cells));
  };
  add("Measurement", &Table1Row::measurement_km, &SeedTable1::measurement_a,
      &SeedTable1::measurement_b);
  add("Scatter (linear, from W)", &Table1Row::scatter_km, &SeedTable1::scatter_a,
      &SeedTable1::scatter_b);
  add("Scatter (Monte Carlo, line)", &Table1Row::scatter_mc_km, nullptr, nullptr);
  add("Scatter (Monte Carlo, parabola)", &Table1Row::scatter_mc_quadratic_km, nullptr, nullptr);
  add("Velocity cut-off", &Table1Row::cutoff_km, &SeedTable1::cutoff, &SeedTable1::cutoff);
  add("Total (linear)", &Table1Row::total_km, &SeedTable1::total_a, &SeedTable1::total_b);
  add("Total (Monte Carlo scatter)", &Table1Row::total_mc_km, nullptr, nullptr);
  t1.notes.push_back(fmt::format(
      "theta_n = {:g} deg, delta_n = {:g} deg, lambda = {:g} deg, sigma_theta = {:g} arcsec, "
      "cut-off {:g} m/s; final midcourse {:g} days before periapsis, 1 sigma {:g} m/s, pointing "
      "{:g} / {:g} deg; A: errors along V, B: normal to V. Monte Carlo: {} samples, seed {}. The "
      "seed's scatter row is read from its Figs. 10 and 12 (T_p = 1 day) for both columns.",
      cfg.theta_n_deg, cfg.delta_n_deg, cfg.lambda_deg, cfg.sigma_theta_arcsec,
      cfg.cutoff_sigma_mps, cfg.midcourse_days_before_periapsis, cfg.dv_sigma_mps,
      cfg.pointing_in_plane_sigma_deg, cfg.pointing_out_of_plane_sigma_deg, cfg.samples, cfg.seed));
  tables.push_back(t1);

  Table det;
  det.id = "table1_details";
  det.title = "Table I ingredients";
  det.stub_header = "T_p (days), pattern";
  det.columns = {{"r", "km", 0},
                 {"sigma_D", "km", 2},
                 {"dr_p/dD", "", 3},
                 {"dr_p/dD MC", "", 3},
                 {"sigma r_p unc.", "km", 1},
                 {"sigma dr", "km", 1},
                 {"dV per km", "m/s", 4},
                 {"RMS dV eq. (3)", "m/s", 3},
                 {"theta perp V", "deg", 2},
                 {"dr_p/dD perp V", "", 3},
                 {"meas. perp V", "km", 1},
                 {"scatter perp V", "km", 1}};
  for (const auto& r : res.table1) {
    det.AddRow(fmt::format("{:g}, {}", r.t_p_days, PatternName(r.pattern)),
               {r.r_km, r.sigma_d_km, r.slope, r.slope_mc, r.sigma_rp_uncorrected_km,
                r.sigma_r_along_km, r.dv_per_km_mps, r.dv_rms_mps, r.theta_perp_v_deg,
                r.slope_perp_v, r.measurement_perp_v_km, r.scatter_perp_v_km});
  }
  det.notes.push_back(
      "Seed: dr_p/dD ~ 0.93 for A at all T_p, 1.06 to 0.90 for B; uncorrected dr_p < 200 km "
      "for A, an order of magnitude more for B; 1 sigma dr < 100 km at the SOI for B.");
  det.notes.push_back(
      "Pattern A at T_p = 0.5 day: D perpendicular to r (theta_n = 90 deg, the seed's Table I "
      "direction) also sees the along-track (timing) dispersion sigma dr through cos(gamma) = "
      "h/(rV); the slope falls to ~0.23 and the scatter rises. The 'perp V' columns take D "
      "perpendicular to V instead: the slope is then the seed's ~0.93, but theta is no longer "
      "90 deg and eq. (5) needs the range (subtended-angle sigma_r), so the measurement row "
      "grows instead. The seed's 6.2 km (0.93 x r sigma_theta) needs both at once.");
  tables.push_back(det);

  Table t2;
  t2.id = "table2";
  t2.number = "II";
  t2.title =
      fmt::format("Allowable ranges for theta_n and delta_n (T_p = {:g} day)", cfg.sweep_t_p_days);
  t2.stub_header = "Midcourse errors";
  t2.columns = {{"theta_n", "deg", 0, "Periapsis radius"},
                {"delta_n", "deg", 0, "Periapsis radius"},
                {"theta_n", "deg", 0, "Plane orientation"},
                {"delta_n", "deg", 0, "Plane orientation"}};
  for (std::size_t pi = 0; pi < res.sweeps.size(); ++pi) {
    const PatternSweeps& s = res.sweeps[pi];
    auto txt = [](const AllowableRange& r) {
      return fmt::format("{:.2f} to {:.2f}", r.lo_deg, r.hi_deg);
    };
    t2.AddRow(
        std::string("ours, ") + PatternName(s.pattern),
        {txt(s.rp_theta_range), txt(s.rp_delta_range), txt(s.i_theta_range), txt(s.i_delta_range)});
    t2.AddRow(std::string("seed, ") + PatternName(s.pattern),
              {kSeedTable2[pi][0], kSeedTable2[pi][1], kSeedTable2[pi][2], kSeedTable2[pi][3]});
  }
  t2.notes.push_back(fmt::format(
      "Allowable: the Monte Carlo total error RSS(scatter, |slope| r sin(theta_n) sigma_theta) "
      "within {:g} x its best value in the sweep (range taken as nominal, as the seed suggests). "
      "Periapsis: theta_n swept at delta_n = 0, then delta_n at the best theta_n; plane: theta_n "
      "at delta_n = 90, then delta_n about 90 at the best theta_n (delta_n > 90 mirrors "
      "delta_n < 90).",
      cfg.allowable_factor));
  tables.push_back(t2);

  Table pl;
  pl.id = "plane";
  pl.title = fmt::format(
      "Plane orientation control (appendix), theta_n = delta_n = 90 deg, T_p = {:g} day",
      cfg.sweep_t_p_days);
  pl.stub_header = "Pattern";
  pl.columns = {{"di/dD", "deg/km", 5}, {"scatter", "deg", 4},      {"scatter MC", "deg", 4},
                {"sigma_i", "deg", 4},  {"sigma i unc.", "deg", 4}, {"dLN/di formula", "", 3},
                {"dLN/di MC", "", 3},   {"RMS dV_pc", "m/s", 3}};
  for (const auto& p : res.plane) {
    pl.AddRow(PatternName(p.pattern),
              {p.di_dD_deg_per_km, p.scatter_i_deg, p.scatter_i_mc_deg, p.sigma_i_deg,
               p.sigma_i_uncorrected_deg, p.node_per_inclination_formula,
               p.node_per_inclination_regression, p.dv_pc_rms_mps});
  }
  pl.notes.push_back(
      "Seed (pattern B, T_p = 0.5 day): di/dD = 0.0073 deg/km, scatter 0.03 deg, sigma_i 0.043 "
      "deg; dLambda_N ~ 0.67 di. The appendix's dLambda_N/di lacks the factor tan(xi_inf); the "
      "formula column uses the derivative of its Lambda_N expression.");
  tables.push_back(pl);

  if (cfg.orientation_source == "transfer") {
    const RangeDetermination& rd = res.range;
    Table rt;
    rt.id = "range_determination";
    rt.title = fmt::format("Midcourse range determination {:g} days from Earth (eqs. (1)-(2))",
                           cfg.days_from_earth);
    rt.stub_header = "Triangle";
    rt.columns = {
        {"r_e", "km", 0},           {"A", "deg", 2},           {"B", "deg", 2}, {"C", "deg", 2},
        {"sigma eq. (1)", "km", 0}, {"sigma eq. (2)", "km", 0}};
    rt.AddRow("vehicle-Earth-Moon", {rd.r_e_km, rd.a_moon_deg, rd.b_moon_deg, rd.c_moon_deg,
                                     rd.sigma_b_moon_km, rd.sigma_c_moon_km});
    rt.AddRow("vehicle-Earth-Sun", {rd.r_e_km, rd.a_sun_deg, rd.b_sun_deg, rd.c_sun_deg,
                                    rd.sigma_b_sun_km, rd.sigma_c_sun_km});
    rt.notes.push_back(
        "Seed: r_e ~ 1 460 000 km; Sun triangle A, B, C = 56.63, 122.91, 0.46 deg, sigma 18 000 "
        "to 20 000 km; Moon triangle A up to ~16 deg, minimum sigma ~250 km. Here r_e is the "
        "geocentric escape hyperbola of the Lambert V_inf, the direction its asymptote.");
    tables.push_back(rt);
  }
  return tables;
}

/// The least-squares line through (d, y) drawn from min(d) to max(d) (the seed's lines "faired
/// through the data points"); slope_out receives its slope.
reports::Series FittedLineSeries(const std::vector<double>& d, const std::vector<double>& y,
                                 const std::string& name, double* slope_out) {
  const double k = FitLine(d, y).first;
  double md = 0, my = 0;
  for (std::size_t i = 0; i < d.size(); ++i) md += d[i] / d.size(), my += y[i] / d.size();
  const double dmin = *std::min_element(d.begin(), d.end());
  const double dmax = *std::max_element(d.begin(), d.end());
  if (slope_out) *slope_out = k;
  return {name,
          {dmin, dmax},
          {my + k * (dmin - md), my + k * (dmax - md)},
          reports::SeriesStyle::kLines};
}

}  // namespace

std::vector<reports::Figure> MakeMarsApproachFigures(const MarsApproachConfig& cfg,
                                                     const MarsApproachResults& res) {
  std::vector<reports::Figure> figs;
  for (std::size_t pi = 0; pi < res.samples.size(); ++pi) {
    const std::string p = PatternName(res.sweeps[pi].pattern);
    const auto& pts = res.samples[pi];
    std::vector<double> d, drp, di, dpl, dv;
    for (const auto& q : pts) {
      d.push_back(q.d_km);
      drp.push_back(q.drp_km);
      di.push_back(q.di_deg);
      dpl.push_back(q.d_plane_km);
      dv.push_back(q.dv_eq3_mps);
    }
    const auto [k, s] = FitLine(d, drp);
    double md = 0, my = 0;
    for (std::size_t i = 0; i < d.size(); ++i) md += d[i] / d.size(), my += drp[i] / d.size();
    const double dmin = *std::min_element(d.begin(), d.end()),
                 dmax = *std::max_element(d.begin(), d.end());
    reports::Figure f;
    f.name = "rp_vs_D_" + p;
    f.title = fmt::format(
        "Δr_p vs D, pattern {} (θn = {:g}°, δn = {:g}°, T_p = {:g} day); scatter {:.1f} km", p,
        cfg.theta_n_deg, cfg.delta_n_deg, cfg.sweep_t_p_days, s);
    f.x = {"D", "km"};
    f.y = {"Δr_p", "km"};
    f.series.push_back({"perturbed trajectories", d, drp, reports::SeriesStyle::kPoints});
    f.series.push_back({fmt::format("fitted line, slope {:.3f}", k),
                        {dmin, dmax},
                        {my + k * (dmin - md), my + k * (dmax - md)},
                        reports::SeriesStyle::kLines});
    figs.push_back(f);
    reports::Figure g;
    g.name = "di_vs_D_" + p;
    g.title =
        fmt::format("Δi vs D, pattern {} (θn = δn = 90°, T_p = {:g} day)", p, cfg.sweep_t_p_days);
    g.x = {"D", "km"};
    g.y = {"Δi", "deg"};
    g.series.push_back({"perturbed trajectories", dpl, di, reports::SeriesStyle::kPoints});
    figs.push_back(g);
    reports::Figure h;
    h.name = "dv_vs_D_" + p;
    h.title =
        fmt::format("Eq. (3) ΔV (λ = {:g}°, lesser root) vs D, pattern {}", cfg.lambda_deg, p);
    h.x = {"D", "km"};
    h.y = {"ΔV", "m/s"};
    h.series.push_back({"perturbed trajectories", d, dv, reports::SeriesStyle::kPoints});
    figs.push_back(h);
  }
  reports::Figure f6;
  f6.name = "fig6_dv_per_km";
  f6.title = "Approach-guidance ΔV per km of r_p vs time to periapsis (λ = 90°)";
  f6.x = {"Time to periapsis", "days"};
  f6.y = {"ΔV per km of r_p", "m/s per km", true};
  f6.series.push_back(
      {"eq. (3)", res.fig6_t_days, res.fig6_dv_per_km_mps, reports::SeriesStyle::kLines});
  figs.push_back(f6);
  for (int which = 0; which < 2; ++which) {
    reports::Figure f;
    f.name = which == 0 ? "sweep_theta_rp" : "sweep_delta_rp";
    f.title = which == 0 ? "Scatter of r_p vs θn (δn = 0)" : "Scatter of r_p vs δn (θn = 90°)";
    f.x = {which == 0 ? "θn" : "δn", "deg"};
    f.y = {"σ r_p", "km", true};
    for (const auto& sw : res.sweeps) {
      const auto& v = which == 0 ? sw.rp_theta : sw.rp_delta;
      std::vector<double> x, y, y2;
      for (const auto& p : v) {
        x.push_back(which == 0 ? p.theta_n_deg : p.delta_n_deg);
        y.push_back(p.scatter_mc_km);
        y2.push_back(p.total_mc_km);
      }
      f.series.push_back({std::string("scatter MC, ") + PatternName(sw.pattern), x, y,
                          reports::SeriesStyle::kLines});
      f.series.push_back({std::string("total MC, ") + PatternName(sw.pattern), x, y2,
                          reports::SeriesStyle::kLines});
    }
    figs.push_back(f);
  }
  if (cfg.orientation_source == "transfer" && !res.range.curve_b_deg.empty()) {
    reports::Figure f3;
    f3.name = "fig3_range_error";
    f3.title =
        fmt::format("Range error vs B, vehicle-Earth-Moon, r_e = {:.0f} km", res.range.r_e_km);
    f3.x = {"B", "deg"};
    f3.y = {"σ r_e", "km", true};
    f3.series.push_back({"eq. (1), A and B measured", res.range.curve_b_deg,
                         res.range.curve_sigma_eq1_km, reports::SeriesStyle::kLines});
    f3.series.push_back({"eq. (2), A and C measured", res.range.curve_b_deg,
                         res.range.curve_sigma_eq2_km, reports::SeriesStyle::kLines});
    f3.markers.push_back({res.range.b_moon_deg, "B on the transfer"});
    figs.push_back(f3);
  }

  // Figs. 7 and 8: gamma vs D for pattern A (the seed's Figs. 7-11 have the midcourse errors
  // along V), D perpendicular to r_n in the nominal plane and that direction rotated.
  for (std::size_t pi = 0; pi < res.samples.size(); ++pi) {
    if (res.sweeps[pi].pattern != MidcoursePattern::kAlongV) continue;
    for (int which = 0; which < 2; ++which) {
      std::vector<double> d, gamma;
      for (const auto& q : res.samples[pi]) {
        d.push_back(which == 0 ? q.d_perp_r_km : q.d_rotated_km);
        gamma.push_back(q.gamma_deg);
      }
      const double scatter = FitLine(d, gamma).second;
      double k = 0;
      reports::Series line = FittedLineSeries(d, gamma, "", &k);
      line.name = fmt::format("fitted line, slope {:.4g} deg/km", k);
      reports::Figure f;
      f.name = which == 0 ? "fig7_gamma_vs_D" : "fig8_gamma_vs_D_rotated";
      f.title = fmt::format(
          "Seed 003 Fig. {}: γ vs D (θn = {:g}°, δn = 0°, T_p = {:g} day, A); scatter {:.4f}°",
          which == 0 ? 7 : 8, which == 0 ? 90.0 : 90.0 + kFig8RotationDeg, cfg.sweep_t_p_days,
          scatter);
      f.x = {"D", "km"};
      f.y = {"Flight-path angle γ", "deg"};
      f.series.push_back({"perturbed trajectories", d, gamma, reports::SeriesStyle::kPoints});
      f.series.push_back(line);
      figs.push_back(f);
    }
  }

  // Fig. 13: dr_p vs D (theta_n = 90 deg, delta_n = 0) at each measurement time.
  for (std::size_t pi = 0; pi < res.deviation_at_times.size(); ++pi) {
    const std::string p = PatternName(res.sweeps[pi].pattern);
    reports::Figure f;
    f.name = "fig13_rp_vs_D_times_" + p;
    f.title = fmt::format(
        "Seed 003 Fig. 13: effect of measurement time on D (θn = 90°, δn = 0°, pattern {})", p);
    f.x = {"D", "km"};
    f.y = {"Δr_p", "km"};
    for (const DeviationAtTime& dt : res.deviation_at_times[pi]) {
      f.series.push_back({fmt::format("T_p = {:g} days", dt.t_p_days), dt.d_km, dt.drp_km,
                          reports::SeriesStyle::kPoints});
    }
    for (const DeviationAtTime& dt : res.deviation_at_times[pi]) {
      double k = 0;
      reports::Series line = FittedLineSeries(dt.d_km, dt.drp_km, "", &k);
      line.name = fmt::format("fit, T_p = {:g} days, slope {:.3f}", dt.t_p_days, k);
      f.series.push_back(line);
    }
    figs.push_back(f);
  }

  // Fig. 18: Delta V_pc vs time to periapsis, curves for fixed plane changes on the nominal and
  // the Monte Carlo's RMS at the measurement times.
  reports::Figure f18;
  f18.name = "fig18_plane_change_dv";
  f18.title = "Seed 003 Fig. 18: plane-change ΔV_pc = 2 V sin(φ/2) (appendix)";
  f18.x = {"Time to periapsis", "days"};
  f18.y = {"ΔV_pc", "m/s"};
  for (std::size_t i = 0; i < res.fig18_phi_deg.size(); ++i) {
    f18.series.push_back({fmt::format("φ = {:g}°, nominal V", res.fig18_phi_deg[i]),
                          res.fig6_t_days, res.fig18_dv_pc_mps[i], reports::SeriesStyle::kLines});
  }
  for (std::size_t pi = 0; pi < res.plane_change_at_times.size(); ++pi) {
    std::vector<double> t, dv;
    for (const PlaneChangeAtTime& pc : res.plane_change_at_times[pi]) {
      t.push_back(pc.t_p_days);
      dv.push_back(pc.rms_dv_pc_mps);
    }
    f18.series.push_back(
        {fmt::format("Monte Carlo RMS, pattern {}", PatternName(res.sweeps[pi].pattern)), t, dv,
         reports::SeriesStyle::kLinesPoints});
  }
  figs.push_back(f18);
  return figs;
}

namespace {

nlohmann::json ResultsToJson(const MarsApproachConfig& cfg, const MarsApproachResults& res) {
  nlohmann::json j;
  j["scenario"] = "mars_approach";
  j["name"] = cfg.name;
  j["v_inf_kms"] = res.nominal.v_inf_kms;
  j["sun_third_body"] = cfg.sun_third_body;
  j["rp_km"] = res.nominal.rp_km;
  j["sun_out_of_plane_deg"] = res.nominal.sun_out_of_plane_rad * c::kRadToDeg;
  j["table1"] = nlohmann::json::array();
  for (const auto& r : res.table1) {
    j["table1"].push_back({{"t_p_days", r.t_p_days},
                           {"pattern", PatternName(r.pattern)},
                           {"measurement_km", r.measurement_km},
                           {"scatter_km", r.scatter_km},
                           {"scatter_mc_km", r.scatter_mc_km},
                           {"cutoff_km", r.cutoff_km},
                           {"total_km", r.total_km},
                           {"total_mc_km", r.total_mc_km},
                           {"scatter_mc_quadratic_km", r.scatter_mc_quadratic_km},
                           {"slope", r.slope},
                           {"slope_mc", r.slope_mc},
                           {"sigma_d_km", r.sigma_d_km},
                           {"range_km", r.r_km},
                           {"dv_per_km_mps", r.dv_per_km_mps},
                           {"dv_rms_mps", r.dv_rms_mps},
                           {"sigma_rp_uncorrected_km", r.sigma_rp_uncorrected_km},
                           {"theta_perp_v_deg", r.theta_perp_v_deg},
                           {"slope_perp_v", r.slope_perp_v},
                           {"measurement_perp_v_km", r.measurement_perp_v_km},
                           {"scatter_perp_v_km", r.scatter_perp_v_km}});
  }
  j["table2"] = nlohmann::json::array();
  for (const auto& s : res.sweeps) {
    auto rj = [](const AllowableRange& r) {
      return nlohmann::json{{"lo_deg", r.lo_deg},
                            {"hi_deg", r.hi_deg},
                            {"best_deg", r.best_deg},
                            {"best_error", r.best_error}};
    };
    j["table2"].push_back({{"pattern", PatternName(s.pattern)},
                           {"rp_theta_n", rj(s.rp_theta_range)},
                           {"rp_delta_n", rj(s.rp_delta_range)},
                           {"plane_theta_n", rj(s.i_theta_range)},
                           {"plane_delta_n", rj(s.i_delta_range)}});
  }
  j["plane"] = nlohmann::json::array();
  for (const auto& p : res.plane) {
    j["plane"].push_back({{"pattern", PatternName(p.pattern)},
                          {"di_dD_deg_per_km", p.di_dD_deg_per_km},
                          {"scatter_i_deg", p.scatter_i_deg},
                          {"scatter_i_mc_deg", p.scatter_i_mc_deg},
                          {"sigma_i_deg", p.sigma_i_deg},
                          {"node_per_inclination_formula", p.node_per_inclination_formula},
                          {"node_per_inclination_regression", p.node_per_inclination_regression},
                          {"dv_pc_rms_mps", p.dv_pc_rms_mps}});
  }
  if (cfg.orientation_source == "transfer") {
    const RangeDetermination& rd = res.range;
    j["range_determination"] = {{"r_e_km", rd.r_e_km},
                                {"moon",
                                 {{"a_deg", rd.a_moon_deg},
                                  {"b_deg", rd.b_moon_deg},
                                  {"c_deg", rd.c_moon_deg},
                                  {"sigma_eq1_km", rd.sigma_b_moon_km},
                                  {"sigma_eq2_km", rd.sigma_c_moon_km}}},
                                {"sun",
                                 {{"a_deg", rd.a_sun_deg},
                                  {"b_deg", rd.b_sun_deg},
                                  {"c_deg", rd.c_sun_deg},
                                  {"sigma_eq1_km", rd.sigma_b_sun_km},
                                  {"sigma_eq2_km", rd.sigma_c_sun_km}}}};
  }
  return j;
}

}  // namespace

int RunMarsApproachCommand(const std::string& config_path,
                           const std::vector<std::string>& overrides, const std::string& out_dir,
                           const std::string& json_path) {
  try {
    const MarsApproachConfig cfg = LoadMarsApproachConfig(config_path, overrides);
    const MarsApproachResults res = RunMarsApproach(cfg);
    const std::vector<Table> tables = MakeTables(cfg, res);
    std::cout << reports::ToMarkdown(tables);
    const std::string json = DumpJson(ResultsToJson(cfg, res));
    if (!out_dir.empty()) {
      const std::vector<reports::Figure> figs = MakeMarsApproachFigures(cfg, res);
      const bool have_gnuplot = reports::GnuplotAvailable();
      reports::WriteReportDirectory(out_dir, [&](reports::ReportDirectory& dir) {
        dir.Write("tables.md", reports::ToMarkdown(tables));
        dir.Write("tables.csv", reports::ToCsv(tables));
        dir.Write("tables.tex", reports::ToLatexDocument(tables));
        dir.Write("results.json", json);
        if (have_gnuplot) {
          for (const auto& f : figs) dir.Write("figures/" + f.name + ".svg", reports::RenderSvg(f));
        }
      });
      if (!have_gnuplot) std::fprintf(stderr, "lincov: gnuplot not found: figures not written\n");
    }
    if (!json_path.empty()) reports::WriteFileAtomically(json_path, json);
    return 0;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "lincov: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "lincov: %s: %s\n", config_path.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lincov: numerical failure: %s\n", e.what());
    return 1;
  }
}

}  // namespace lincov
