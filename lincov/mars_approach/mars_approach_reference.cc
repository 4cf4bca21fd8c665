#include "lincov/mars_approach/mars_approach_reference.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>

#include "models/ephemeris.h"
#include "models/kepler.h"
#include "models/mars_dynamics.h"
#include "models/time_scales.h"
#include "transition/lambert.h"

namespace lincov {
namespace c = constants;
namespace {

using mars::kDay;

/// ERFA planet numbers (eraPlan94): Earth, Mars.
constexpr int kErfaEarth = 3;
constexpr int kErfaMars = 4;
/// Mean obliquity of the ecliptic at J2000, IAU 2006 (84381.406 arcsec): the ecliptic pole in
/// GCRS axes is the reference normal of the prograde heliocentric transfer.
constexpr double kObliquityJ2000Rad = 84381.406 * c::kArcsecToRad;
/// V_inf bracket for the T(r_soi -> periapsis) = t_soi solve, km/s (any approach hyperbola).
constexpr double kVinfLoKms = 0.05, kVinfHiKms = 30.0;
/// Sun table (dynamics.sun_third_body): node spacing, s (Hermite error ~1e-5 km, see
/// models/mars_dynamics.h), and the margin of its span beyond the flight, s.
constexpr double kSunTableStepS = 0.25 * kDay;
constexpr double kSunTableMarginS = kDay;
/// First trial step of the integration, s (the controller adapts it at once).
constexpr double kInitialStepS = 60.0;

Vector3d RaDec(double ra_deg, double dec_deg) {
  const double ra = ra_deg * c::kDegToRad, dec = dec_deg * c::kDegToRad;
  return Vector3d(std::cos(dec) * std::cos(ra), std::cos(dec) * std::sin(ra), std::sin(dec));
}

Vector3d EclipticPole() {
  return Vector3d(0.0, -std::sin(kObliquityJ2000Rad), std::cos(kObliquityJ2000Rad));
}

}  // namespace

double HyperbolaTimeToPeriapsis(double r, double rp, double v_inf, double mu) {
  const double a = -mu / (v_inf * v_inf);
  const double e = 1.0 - rp / a;
  const double cosh_f = (1.0 - r / a) / e;
  const double f = std::acosh(cosh_f);
  return std::sqrt(-a * a * a / mu) * (e * std::sinh(f) - f);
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
    return HyperbolaTimeToPeriapsis(cfg.soi_radius_km, n.rp_km, v, n.mu) - t_soi;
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

namespace mars {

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

}  // namespace mars
}  // namespace lincov
