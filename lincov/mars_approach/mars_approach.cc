#include "lincov/mars_approach/mars_approach.h"

#include <ceres/jet.h>
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <tuple>

#include "lincov/engine/covariance_events.h"
#include "lincov/sampling/parallel_for.h"
#include "lincov/sampling/progress_bar.h"
#include "lincov/sampling/psd_check.h"
#include "lincov/sampling/sample_stream.h"
#include "lincov/scenario/report_writer.h"
#include "models/approach_guidance.h"
#include "models/constants.h"
#include "models/ephemeris.h"
#include "models/gravity.h"
#include "models/kepler.h"
#include "models/mars_dynamics.h"
#include "models/time_scales.h"
#include "transition/lambert.h"
#include "transition/propagator.h"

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
/// First trial step of the integration, s (the controller adapts it at once).
constexpr double kInitialStepS = 60.0;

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

ConditionalFit ConditionalLinearFit(const Vector6d& a, const Vector6d& g, const Matrix6d& w) {
  // An exact (noise-free) observation of D read along g (lincov/engine).
  const ScalarObservationMoments m = ObserveScalarAlong(a, 0.0, g, w);
  ConditionalFit l;
  l.slope = m.slope;
  l.scatter = std::sqrt(m.variance_after);
  l.sigma_y = std::sqrt(m.variance_before);
  return l;
}

Vector6d PeriapsisRadiusGradient(const Vector6d& x, double mu) { return RpGradient(x, mu); }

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
        "approach: no V_inf in [{}, {}] km/s reaches periapsis {:g} km from {:g} km in {:g} days "
        "(the hyperbola set by mars.radius_km + approach.periapsis_altitude_km, "
        "approach.sphere_of_influence_km and approach.t_soi_days: change one of them)",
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
        "orientation.sun_out_of_plane_deg: the Sun is {:.2f} deg from the approach asymptote; it "
        "cannot be {:.2f} deg out of a plane containing the asymptote (at most the Sun's angle "
        "from the asymptote or from its reverse)",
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
  SampleStream stream(cfg.seed, static_cast<std::uint64_t>(k), static_cast<std::uint32_t>(p));
  const double e = stream.Normal() * cfg.dv_sigma_mps / kMpsPerKms;
  const double ei = stream.Normal() * cfg.pointing_in_plane_sigma_deg * c::kDegToRad;
  const double eo = stream.Normal() * cfg.pointing_out_of_plane_sigma_deg * c::kDegToRad;
  const Vector3d u =
      std::cos(eo) * (std::cos(ei) * along + std::sin(ei) * across) + std::sin(eo) * normal;
  return e * u;
}

// ------------------------------------------------------------------------------------------
// The run, stage by stage: setup, Monte Carlo, linear W, Table I, sweeps (Table II, plane
// control, the figures' samples), Figs. 6 and 18, range determination.

namespace {

constexpr MidcoursePattern kPatterns[2] = {MidcoursePattern::kAlongV, MidcoursePattern::kNormalV};

/// What every stage shares: the config, the nominal, the dynamics, the final-midcourse state,
/// the frame of its errors and the evaluation times.
struct ApproachSetup {
  ApproachSetup(const MarsApproachConfig& config, const MarsApproachNominal& nominal);

  /// State at tb1 (s before periapsis) from x0 at tb0 (6x1, km, km/s, Mars-centred GCRS).
  Vector6d Flow(double tb0, const Vector6d& x0, double tb1) const {
    return propagator.Propagate(nom.t_periapsis - tb0, x0, nom.t_periapsis - tb1);
  }
  /// Phi(tb, t_mc) (6x6, [r; v], km, km/s) along the flow from the final midcourse state: the
  /// variational equations integrated with the state (transition::Propagator).
  Matrix6d StmFromMidcourse(double tb) const {
    return propagator.PropagateWithStm(nom.t_periapsis - t_mc, x_mc, nom.t_periapsis - tb).phi;
  }
  /// The nominal state tb seconds before periapsis.
  Vector6d NominalAt(double tb) const {
    return cfg.sun_third_body ? Flow(0.0, nom.x_periapsis, tb) : nom.StateBefore(tb);
  }
  /// Index in `eval` of the time t_days before periapsis.
  std::size_t EvalIndex(double t_days) const {
    return static_cast<std::size_t>(
        std::find_if(eval.begin(), eval.end(),
                     [&](double t) { return std::abs(t - t_days * kDay) < 1e-6; }) -
        eval.begin());
  }

  const MarsApproachConfig& cfg;
  const MarsApproachNominal& nom;
  double mu;
  double t_mc;                        ///< final midcourse, s before periapsis
  transition::Propagator propagator;  ///< Mars (and the Sun): state and STM
  Vector6d x_mc;                      ///< nominal state at the final midcourse
  Vector6d x_frame;  ///< a state whose V and orbit normal give the midcourse error frame
  double sigma_theta, sigma_alpha, lambda, sigma_c;  ///< rad, rad, rad, km/s
  std::vector<double> eval;  ///< evaluation times, s before periapsis, decreasing
};

ApproachSetup::ApproachSetup(const MarsApproachConfig& config, const MarsApproachNominal& nominal)
    : cfg(config),
      nom(nominal),
      mu(nominal.mu),
      t_mc(config.midcourse_days_before_periapsis * kDay),
      // Dynamics: Mars two-body, or with the Sun as a third body (dynamics.sun_third_body).
      // With the Sun the nominal is the seed's periapsis state propagated back with the Sun (so
      // its periapsis is the seed's), the Monte Carlo runs with the Sun, and W uses the STM of
      // that flow (its variational equations); r_p, eq. (3) and D stay the two-body (osculating)
      // quantities at T_p as in the seed's procedure.
      propagator(
          models::MarsApproachGravity(
              config.sun_third_body ? std::make_shared<const models::SunFromMarsTable>(
                                          nominal.t_periapsis - t_mc - kSunTableMarginS,
                                          nominal.t_periapsis + kSunTableMarginS, kSunTableStepS)
                                    : nullptr),
          transition::PropagatorOptions{config.rel_tol, config.abs_tol, kInitialStepS}),
      sigma_theta(config.sigma_theta_arcsec * c::kArcsecToRad),
      sigma_alpha(config.sigma_alpha_arcsec * c::kArcsecToRad),
      lambda(config.lambda_deg * c::kDegToRad),
      sigma_c(config.cutoff_sigma_mps / kMpsPerKms) {
  x_mc = NominalAt(t_mc);
  // The frame of the midcourse errors (along V, in-plane and out-of-plane): V at midcourse and
  // the nominal approach plane. Two-body the osculating plane at midcourse is that plane; with
  // the Sun it is not (at 2.5e6 km, b / r = 0.2 deg, while the Sun turns V by ~0.6 deg), so the
  // plane is taken at periapsis: x_frame = [V x h_p; V] has V and that plane's normal h_p.
  const Vector3d h_p = nom.x_periapsis.head<3>().cross(nom.x_periapsis.tail<3>()).normalized();
  x_frame = x_mc;
  if (cfg.sun_third_body) x_frame.head<3>() = x_mc.tail<3>().cross(h_p);
  // Evaluation times (s before periapsis), decreasing = forward in time.
  eval = cfg.t_p_days;
  eval.push_back(cfg.sweep_t_p_days);
  for (double& t : eval) t *= kDay;
  std::sort(eval.begin(), eval.end(), std::greater<double>());
  eval.erase(std::unique(eval.begin(), eval.end()), eval.end());
}

/// The Monte Carlo states: mc[p][k][j] is sample k of pattern index p at evaluation time
/// eval[j] (6x1, km, km/s, Mars-centred GCRS axes).
using ApproachMonteCarlo = std::vector<std::vector<std::vector<Vector6d>>>;

/// A stage's progress: the context's callback and, when asked, the stderr bar. Tick() may be
/// called from any thread.
class StageProgress {
 public:
  StageProgress(const RunContext& context, std::string stage, int total)
      : context_(context),
        stage_(std::move(stage)),
        total_(total),
        bar_(stage_, context.progress_bar, total) {}
  ~StageProgress() { bar_.Finish(); }
  StageProgress(const StageProgress&) = delete;
  StageProgress& operator=(const StageProgress&) = delete;
  void Tick() {
    bar_.Tick();
    const long long done = ++done_;
    if (context_.progress) context_.progress(stage_, done, total_);
  }

 private:
  const RunContext& context_;
  std::string stage_;
  long long total_;
  ProgressBar bar_;
  std::atomic<long long> done_{0};
};

/// Each sample from its own stream (seed, pattern, index), `context.threads` at a time; the
/// cancel flag is checked before every sample.
ApproachMonteCarlo RunApproachMonteCarlo(const ApproachSetup& s, const RunContext& context) {
  const int n = s.cfg.samples;
  ApproachMonteCarlo mc(2, std::vector<std::vector<Vector6d>>(n));
  // Error frame per pattern: along (d), across (p), normal (h_hat).
  Vector3d along[2], across[2];
  const Vector3d v_hat = s.x_frame.tail<3>().normalized();
  const Vector3d h_hat = s.x_frame.head<3>().cross(s.x_frame.tail<3>()).normalized();
  const Vector3d n_hat = v_hat.cross(h_hat);
  for (int pi = 0; pi < 2; ++pi) {
    along[pi] = kPatterns[pi] == MidcoursePattern::kAlongV ? v_hat : n_hat;
    across[pi] = kPatterns[pi] == MidcoursePattern::kAlongV ? n_hat : v_hat;
  }
  StageProgress progress(context, "Mars approach Monte Carlo", 2 * n);
  ParallelFor(2 * n, context.threads, [&](int i) {
    CheckCancel(context.cancel);
    const int pi = i / n, k = i % n;
    Vector6d x = s.x_mc;
    x.tail<3>() += MidcourseErrorSample(s.cfg, pi, k, along[pi], across[pi], h_hat);
    double t = s.t_mc;
    std::vector<Vector6d>& states = mc[pi][k];
    for (double tb : s.eval) {
      x = s.Flow(t, x, tb);
      t = tb;
      states.push_back(x);
    }
    progress.Tick();
  });
  return mc;
}

/// Linear W at t_before (s before periapsis) for pattern index pi (6x6, km, km/s, Mars-centred
/// GCRS axes): W = Phi W0 Phi^T, W0 = diag(0, W_v) the final midcourse velocity covariance,
/// Phi = Phi(t_before, t_mc) of the flow (two-body, or with the Sun), by the engine's
/// PropagateCovariance.
Matrix6d LinearW(const ApproachSetup& s, int pi, double t_before) {
  const MarsApproachConfig& cfg = s.cfg;
  Matrix6d w = EmbedVelocityCovariance(
      MidcourseVelocityCovariance(s.x_frame, kPatterns[pi], cfg.dv_sigma_mps / kMpsPerKms,
                                  cfg.pointing_in_plane_sigma_deg * c::kDegToRad,
                                  cfg.pointing_out_of_plane_sigma_deg * c::kDegToRad));
  PropagateCovariance(s.StmFromMidcourse(t_before), &w);
  RequirePsd(w,
             fmt::format("W at T_p = {:.3f} days (pattern {}{})", t_before / kDay,
                         PatternName(kPatterns[pi]), cfg.sun_third_body ? ", with the Sun" : ""));
  return w;
}

/// Linear and Monte Carlo statistics of a quantity (r_p or inclination) against D along l.
struct Stats {
  Linear lin;
  double slope_mc, scatter_mc, scatter_mc_quadratic;
};

/// Stats at evaluation time j (nominal xn there, W there) for pattern index pi.
Stats FitStats(const ApproachSetup& s, const ApproachMonteCarlo& mc, int pi, std::size_t j,
               const Vector6d& xn, const Matrix6d& w, const Vector3d& l, bool inclination) {
  Vector6d a = Vector6d::Zero();
  a.head<3>() = l;
  const Vector6d g = inclination ? InclinationGradient(xn) : RpGradient(xn, s.mu);
  Stats st{LinearStats(a, g, w), 0, 0, 0};
  const int n = s.cfg.samples;
  std::vector<double> dd(n), yy(n);
  const double y0 = inclination ? models::Inclination(xn) : PeriapsisRadiusT(xn, s.mu);
  for (int k = 0; k < n; ++k) {
    const Vector6d& xa = mc[pi][k][j];
    dd[k] = models::DeviationFromPositions(l, xa.head<3>(), xn.head<3>());
    yy[k] = (inclination ? models::Inclination(xa) : PeriapsisRadiusT(xa, s.mu)) - y0;
  }
  std::tie(st.slope_mc, st.scatter_mc) = FitLine(dd, yy);
  st.scatter_mc_quadratic = QuadraticResidual(dd, yy);
  return st;
}

/// The measurement geometry of Table I at one T_p (both patterns share it).
struct Table1Geometry {
  double t_p_days;
  std::size_t j;     ///< evaluation index
  Vector6d xn;       ///< nominal state
  double r;          ///< nominal range, km
  Vector3d l;        ///< D direction (theta_n from the line of sight)
  Vector3d l_v;      ///< the comparison direction perpendicular to V
  double theta_v;    ///< theta of l_v, rad
  double sigma_r;    ///< subtended-angle range sigma, km
  double sigma_d;    ///< eq. (5), km
  double dv_per_km;  ///< |dDeltaV/dr_p|, km/s per km
};

Table1Geometry MakeTable1Geometry(const ApproachSetup& s, double tp) {
  const MarsApproachConfig& cfg = s.cfg;
  Table1Geometry g;
  g.t_p_days = tp;
  g.j = s.EvalIndex(tp);
  g.xn = s.NominalAt(tp * kDay);
  const Vector6d& xn = g.xn;
  g.r = xn.head<3>().norm();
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
  g.l = DeviationDirection(xn, theta_n, cfg.delta_n_deg * c::kDegToRad);
  // The comparison direction: perpendicular to the nominal V in the plane of V and t_hat,
  // tilted delta_n out of the orbit plane like l.
  const Vector3d h_hat = xn.head<3>().cross(xn.tail<3>()).normalized();
  Vector3d n_v = xn.tail<3>().normalized().cross(h_hat);
  if (n_v.dot(DeviationDirection(xn, c::kPi / 2, 0.0)) < 0.0) n_v = -n_v;
  const double delta_n = cfg.delta_n_deg * c::kDegToRad;
  g.l_v = std::cos(delta_n) * n_v + std::sin(delta_n) * h_hat;
  g.theta_v = models::StarToBodyAngle(g.l_v, xn.head<3>());
  g.sigma_r =
      models::SigmaRangeSubtended(g.r, cfg.mars_radius_km, cfg.sigma_radius_km, s.sigma_alpha);
  g.sigma_d = models::SigmaDeviation(theta_n, g.r, g.sigma_r, s.sigma_theta);
  g.dv_per_km = DvPerKm(xn, s.lambda, s.nom.rp_km, s.mu);
  return g;
}

/// Table I's entries for pattern index pi at the geometry g.
Table1Row MakeTable1Row(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                        const Table1Geometry& g, int pi) {
  const Vector6d& xn = g.xn;
  const Matrix6d w = LinearW(s, pi, g.t_p_days * kDay);
  const Stats st = FitStats(s, mc, pi, g.j, xn, w, g.l, false);
  Table1Row row;
  row.t_p_days = g.t_p_days;
  row.pattern = kPatterns[pi];
  row.r_km = g.r;
  row.sigma_d_km = g.sigma_d;
  row.slope = st.lin.slope;
  row.slope_mc = st.slope_mc;
  row.measurement_km = std::abs(st.lin.slope) * g.sigma_d;
  {
    Vector6d a_v = Vector6d::Zero();
    a_v.head<3>() = g.l_v;
    const ConditionalFit fv = ConditionalLinearFit(a_v, RpGradient(xn, s.mu), w);
    row.theta_perp_v_deg = g.theta_v * c::kRadToDeg;
    row.slope_perp_v = fv.slope;
    row.scatter_perp_v_km = fv.scatter;
    row.measurement_perp_v_km =
        std::abs(fv.slope) * models::SigmaDeviation(g.theta_v, g.r, g.sigma_r, s.sigma_theta);
  }
  row.scatter_km = st.lin.scatter;
  row.scatter_mc_km = st.scatter_mc;
  row.scatter_mc_quadratic_km = st.scatter_mc_quadratic;
  row.cutoff_km = s.sigma_c / g.dv_per_km;
  row.total_km = std::sqrt(row.measurement_km * row.measurement_km +
                           row.scatter_km * row.scatter_km + row.cutoff_km * row.cutoff_km);
  row.total_mc_km =
      std::sqrt(row.measurement_km * row.measurement_km + row.scatter_mc_km * row.scatter_mc_km +
                row.cutoff_km * row.cutoff_km);
  row.sigma_rp_uncorrected_km = st.lin.sigma_y;
  const Vector3d r_hat = xn.head<3>().normalized();
  row.sigma_r_along_km = std::sqrt(r_hat.dot(w.topLeftCorner<3, 3>() * r_hat));
  row.dv_per_km_mps = g.dv_per_km * kMpsPerKms;
  double ss = 0;
  for (int k = 0; k < s.cfg.samples; ++k) {
    const double dv = ApproachDeltaVEq3(mc[pi][k][g.j], s.lambda, s.nom.rp_km, s.mu).lesser;
    ss += dv * dv;
  }
  row.dv_rms_mps = std::sqrt(ss / s.cfg.samples) * kMpsPerKms;
  return row;
}

/// Table I: per T_p of guidance.t_p_days, pattern A then B.
std::vector<Table1Row> MakeTable1(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                                  const RunContext& context) {
  std::vector<Table1Row> rows;
  for (double tp : s.cfg.t_p_days) {
    CheckCancel(context.cancel);
    const Table1Geometry g = MakeTable1Geometry(s, tp);
    for (int pi = 0; pi < 2; ++pi) rows.push_back(MakeTable1Row(s, mc, g, pi));
  }
  return rows;
}

/// The sweep time's nominal, its W and the sample index there.
struct SweepGeometry {
  int pi;
  std::size_t js;  ///< evaluation index of sweep.t_p_days
  Vector6d xs;     ///< nominal state
  double rs;       ///< nominal range, km
  Matrix6d w;      ///< linear W (6x6, km, km/s)
};

SweepGeometry MakeSweepGeometry(const ApproachSetup& s, int pi) {
  SweepGeometry g;
  g.pi = pi;
  g.js = s.EvalIndex(s.cfg.sweep_t_p_days);
  g.xs = s.NominalAt(s.cfg.sweep_t_p_days * kDay);
  g.rs = g.xs.head<3>().norm();
  g.w = LinearW(s, pi, s.cfg.sweep_t_p_days * kDay);
  return g;
}

/// One sweep point: D at (th_deg, de_deg), statistics of r_p (or the inclination, deg units).
DirectionSweepPoint SweepPoint(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                               const SweepGeometry& g, double th_deg, double de_deg, bool incl) {
  const double th = th_deg * c::kDegToRad;
  const Vector3d l = DeviationDirection(g.xs, th, de_deg * c::kDegToRad);
  const Stats st = FitStats(s, mc, g.pi, g.js, g.xs, g.w, l, incl);
  const double unit = incl ? c::kRadToDeg : 1.0;
  DirectionSweepPoint p;
  p.theta_n_deg = th_deg;
  p.delta_n_deg = de_deg;
  p.slope = st.lin.slope * unit;
  p.scatter_km = st.lin.scatter * unit;
  p.scatter_mc_km = st.scatter_mc * unit;
  const double meas = std::abs(st.lin.slope) * unit * g.rs * std::sin(th) * s.sigma_theta;
  p.total_km = std::hypot(meas, p.scatter_km);
  p.total_mc_km = std::hypot(meas, p.scatter_mc_km);
  return p;
}

/// Table II's sweeps of one pattern; the points `context.threads` at a time, each into its own
/// slot (so the result does not depend on the threads).
PatternSweeps MakePatternSweeps(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                                const SweepGeometry& g, const RunContext& context) {
  const MarsApproachConfig& cfg = s.cfg;
  PatternSweeps sw;
  sw.pattern = kPatterns[g.pi];
  const double hw = cfg.theta_sweep_half_width_deg, ts = cfg.theta_sweep_step_deg;
  const int nt = static_cast<int>(std::round(2 * hw / ts));
  const double ds = cfg.delta_sweep_step_deg;
  const int nd = static_cast<int>(std::round(180.0 / ds));
  const int np = static_cast<int>(std::round(2 * kPlaneDeltaHalfWidthDeg / ds));
  StageProgress progress(context,
                         fmt::format("Mars approach sweeps, pattern {}", PatternName(sw.pattern)),
                         2 * (nt + 1) + nd + 1 + np + 1);
  sw.rp_theta.resize(nt + 1);
  sw.i_theta.resize(nt + 1);
  ParallelFor(nt + 1, context.threads, [&](int i) {
    CheckCancel(context.cancel);
    const double th = 90.0 - hw + i * ts;
    sw.rp_theta[i] = SweepPoint(s, mc, g, th, 0.0, false);
    sw.i_theta[i] = SweepPoint(s, mc, g, th, 90.0, true);
    progress.Tick();
    progress.Tick();
  });
  sw.rp_theta_range = FindRange(sw.rp_theta, true, cfg.allowable_factor);
  sw.i_theta_range = FindRange(sw.i_theta, true, cfg.allowable_factor);
  // delta_n sweeps at the best theta_n of the theta_n sweep.
  sw.rp_delta.resize(nd + 1);
  sw.i_delta.resize(np + 1);
  ParallelFor(nd + 1 + np + 1, context.threads, [&](int i) {
    CheckCancel(context.cancel);
    if (i <= nd) {
      sw.rp_delta[i] = SweepPoint(s, mc, g, sw.rp_theta_range.best_deg, -90.0 + i * ds, false);
    } else {
      const int m = i - (nd + 1);
      sw.i_delta[m] = SweepPoint(s, mc, g, sw.i_theta_range.best_deg,
                                 90.0 - kPlaneDeltaHalfWidthDeg + m * ds, true);
    }
    progress.Tick();
  });
  sw.rp_delta_range = FindRange(sw.rp_delta, false, cfg.allowable_factor);
  sw.i_delta_range = FindRange(sw.i_delta, false, cfg.allowable_factor);
  return sw;
}

/// Plane control (appendix) at the sweep time, theta_n = delta_n = 90 deg.
PlaneControl MakePlaneControl(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                              const SweepGeometry& g) {
  const MarsApproachConfig& cfg = s.cfg;
  const Vector6d& xs = g.xs;
  const double sigma_d_s = g.rs * s.sigma_theta;  // eq. (7); range taken as nominal (see notes)
  PlaneControl pc;
  pc.pattern = kPatterns[g.pi];
  const Vector3d l_plane = DeviationDirection(xs, c::kPi / 2, c::kPi / 2);
  const Stats si = FitStats(s, mc, g.pi, g.js, xs, g.w, l_plane, true);
  pc.di_dD_deg_per_km = si.lin.slope * c::kRadToDeg;
  pc.scatter_i_deg = si.lin.scatter * c::kRadToDeg;
  pc.scatter_i_mc_deg = si.scatter_mc * c::kRadToDeg;
  pc.sigma_i_deg = std::hypot(pc.scatter_i_mc_deg, pc.di_dD_deg_per_km * sigma_d_s);
  pc.sigma_i_uncorrected_deg = si.lin.sigma_y * c::kRadToDeg;
  const Vector6d x_soi = s.nom.StateBefore(cfg.t_soi_days * kDay);
  const double xi_inf = std::asin(x_soi.tail<3>().normalized().z());
  pc.node_per_inclination_formula =
      models::NodeShiftPerInclination(models::Inclination(xs), xi_inf);
  // Regression of the node change on the inclination change, and the plane-change Delta V.
  double sii = 0, sni = 0, mi = 0, mn = 0, ssdv = 0;
  std::vector<double> di(cfg.samples), dn(cfg.samples);
  const Vector3d h_n = xs.head<3>().cross(xs.tail<3>()).normalized();
  for (int k = 0; k < cfg.samples; ++k) {
    const Vector6d& xa = mc[g.pi][k][g.js];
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
  return pc;
}

/// Samples for the figures at the sweep time (Table I direction, the plane direction, and Figs.
/// 7-8: in the nominal plane perpendicular to r_n, and that rotated kFig8RotationDeg in it).
std::vector<ScatterSample> MakeScatterSamples(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                                              const SweepGeometry& g) {
  const MarsApproachConfig& cfg = s.cfg;
  const Vector6d& xs = g.xs;
  std::vector<ScatterSample> pts;
  const Vector3d l_plane = DeviationDirection(xs, c::kPi / 2, c::kPi / 2);
  const Vector3d l_rp =
      DeviationDirection(xs, cfg.theta_n_deg * c::kDegToRad, cfg.delta_n_deg * c::kDegToRad);
  const Vector3d l_perp_r = DeviationDirection(xs, c::kPi / 2, 0.0);
  const Vector3d l_rotated =
      DeviationDirection(xs, c::kPi / 2 + kFig8RotationDeg * c::kDegToRad, 0.0);
  for (int k = 0; k < cfg.samples; ++k) {
    const Vector6d& xa = mc[g.pi][k][g.js];
    ScatterSample q;
    q.d_km = models::DeviationFromPositions(l_rp, xa.head<3>(), xs.head<3>());
    q.drp_km = PeriapsisRadiusT(xa, s.mu) - s.nom.rp_km;
    q.di_deg = (models::Inclination(xa) - models::Inclination(xs)) * c::kRadToDeg;
    q.d_plane_km = models::DeviationFromPositions(l_plane, xa.head<3>(), xs.head<3>());
    q.dv_eq3_mps = ApproachDeltaVEq3(xa, s.lambda, s.nom.rp_km, s.mu).lesser * kMpsPerKms;
    q.gamma_deg = models::FlightPathAngle(xa) * c::kRadToDeg;
    q.d_perp_r_km = models::DeviationFromPositions(l_perp_r, xa.head<3>(), xs.head<3>());
    q.d_rotated_km = models::DeviationFromPositions(l_rotated, xa.head<3>(), xs.head<3>());
    pts.push_back(q);
  }
  return pts;
}

/// Figs. 13 and 18 at every evaluation time for pattern index pi: D perpendicular to r_n in the
/// nominal plane (theta_n = 90 deg, delta_n = 0, the seed's Fig. 13) against dr_p of the
/// osculating conic, and the plane change from the perturbed to the nominal orbit plane.
void AddAtEvaluationTimes(const ApproachSetup& s, const ApproachMonteCarlo& mc, int pi,
                          MarsApproachResults& res) {
  const int n = s.cfg.samples;
  std::vector<DeviationAtTime> by_time;
  std::vector<PlaneChangeAtTime> plane_by_time;
  for (std::size_t j = 0; j < s.eval.size(); ++j) {
    const Vector6d xn = s.NominalAt(s.eval[j]);
    const Vector3d l = DeviationDirection(xn, c::kPi / 2, 0.0);
    const Vector3d hn = xn.head<3>().cross(xn.tail<3>()).normalized();
    const double rp_n = PeriapsisRadiusT(xn, s.mu);
    DeviationAtTime dt;
    dt.t_p_days = s.eval[j] / kDay;
    double ss_tilt = 0, ss_dv = 0;
    for (int k = 0; k < n; ++k) {
      const Vector6d& xa = mc[pi][k][j];
      dt.d_km.push_back(models::DeviationFromPositions(l, xa.head<3>(), xn.head<3>()));
      dt.drp_km.push_back(PeriapsisRadiusT(xa, s.mu) - rp_n);
      const Vector3d ha = xa.head<3>().cross(xa.tail<3>()).normalized();
      const double phi = std::atan2(ha.cross(hn).norm(), ha.dot(hn));
      const double dv = models::PlaneChangeDeltaV(xa.tail<3>().norm(), phi).dv;
      ss_tilt += phi * phi;
      ss_dv += dv * dv;
    }
    by_time.push_back(std::move(dt));
    plane_by_time.push_back({s.eval[j] / kDay, std::sqrt(ss_tilt / n) * c::kRadToDeg,
                             std::sqrt(ss_dv / n) * kMpsPerKms});
  }
  res.deviation_at_times.push_back(std::move(by_time));
  res.plane_change_at_times.push_back(std::move(plane_by_time));
}

/// Sweeps (Table II), plane control, the figures' samples and Figs. 13/18 data, per pattern.
void AddSweeps(const ApproachSetup& s, const ApproachMonteCarlo& mc, const RunContext& context,
               MarsApproachResults& res) {
  for (int pi = 0; pi < 2; ++pi) {
    CheckCancel(context.cancel);
    const SweepGeometry g = MakeSweepGeometry(s, pi);
    res.sweeps.push_back(MakePatternSweeps(s, mc, g, context));
    res.plane.push_back(MakePlaneControl(s, mc, g));
    res.samples.push_back(MakeScatterSamples(s, mc, g));
    AddAtEvaluationTimes(s, mc, pi, res);
  }
}

/// Figure 6 (Delta V per km of r_p vs time) and Figure 18's curves (Delta V_pc on the nominal
/// for fixed plane changes, on Fig. 6's time grid).
void AddFig6AndFig18(const ApproachSetup& s, MarsApproachResults& res) {
  const MarsApproachNominal& nom = s.nom;
  for (double t = kFig6FirstDays; t <= kFig6LastDays + 1e-9; t += kFig6StepDays) {
    res.fig6_t_days.push_back(t);
    res.fig6_dv_per_km_mps.push_back(DvPerKm(nom.StateBefore(t * kDay), s.lambda, nom.rp_km, s.mu) *
                                     kMpsPerKms);
  }
  res.fig18_phi_deg.assign(std::begin(kFig18PlaneChangeDeg), std::end(kFig18PlaneChangeDeg));
  for (double phi_deg : res.fig18_phi_deg) {
    std::vector<double> dv;
    for (double t : res.fig6_t_days) {
      const double v = nom.StateBefore(t * kDay).tail<3>().norm();
      dv.push_back(models::PlaneChangeDeltaV(v, phi_deg * c::kDegToRad).dv * kMpsPerKms);
    }
    res.fig18_dv_pc_mps.push_back(std::move(dv));
  }
}

/// The vehicle-Earth range days_from_earth after departure on the geocentric escape hyperbola of
/// the Lambert V_inf (parking orbit periapsis), km.
double EscapeRangeKm(const MarsApproachConfig& cfg, const MarsApproachNominal& nom) {
  const double rp_e = c::kRadiusEarth + cfg.parking_altitude_km;
  const double vinf = nom.v_inf_departure_kms;
  const double t_out = cfg.days_from_earth * kDay;
  auto g = [&](double r) { return TimeFromRadiusToPeriapsis(r, rp_e, vinf, c::kGmEarth) - t_out; };
  // A bracket for any t_out > 0: g(rp_e) = -t_out < 0 and, the speed falling outward from its
  // periapsis value v_p, r(t_out) <= rp_e + v_p t_out. The ends used since the seed's 5 days (just
  // above the periapsis, 10 V_inf t_out) are kept wherever they bracket the root: days_from_earth
  // down to seconds after departure are then solved as well, the default's iterates unchanged.
  const double v_p = std::sqrt(vinf * vinf + 2.0 * c::kGmEarth / rp_e);
  const double lo = g(rp_e * (1 + 1e-9)) < 0.0 ? rp_e * (1 + 1e-9) : rp_e;
  const double hi = std::max(vinf * t_out * 10.0, rp_e + v_p * t_out);
  std::uintmax_t it = 200;
  const auto br = boost::math::tools::toms748_solve(
      g, lo, hi, [](double a, double b) { return std::abs(b - a) <= 1e-12 * b; }, it);
  return 0.5 * (br.first + br.second);
}

}  // namespace

Matrix6d FinalMidcourseDispersion(const MarsApproachNominal& nominal,
                                  const MarsApproachConfig& config, MidcoursePattern pattern,
                                  double t_before_s) {
  return LinearW(ApproachSetup(config, nominal), pattern == kPatterns[0] ? 0 : 1, t_before_s);
}

RangeDetermination MakeRangeDetermination(const MarsApproachConfig& cfg,
                                          const MarsApproachNominal& nom) {
  RangeDetermination rd;
  rd.r_e_km = EscapeRangeKm(cfg, nom);
  const Vector3d r_e_vec = rd.r_e_km * nom.v_inf_departure_hat;  // along the asymptote
  const double t5 = nom.t_departure + cfg.days_from_earth * kDay;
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
  const double b_sun = std::acos(std::clamp(r_e_vec.normalized().dot(sun.normalized()), -1.0, 1.0));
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
  return rd;
}

MarsApproachResults RunMarsApproach(const MarsApproachConfig& cfg, const RunContext& context) {
  MarsApproachResults res;
  res.nominal = BuildMarsApproachNominal(cfg);
  const ApproachSetup setup(cfg, res.nominal);
  const ApproachMonteCarlo mc = RunApproachMonteCarlo(setup, context);
  res.table1 = MakeTable1(setup, mc, context);
  AddSweeps(setup, mc, context, res);
  AddFig6AndFig18(setup, res);
  // Range determination 5 days from Earth (transfer geometry).
  if (cfg.orientation_source == "transfer") res.range = MakeRangeDetermination(cfg, res.nominal);
  return res;
}

}  // namespace lincov
