#include "models/landing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "models/constants.h"

namespace lincov::models {
namespace {
constexpr int kMaxIterations = 100;
constexpr double kAngleTolerance = 1e-15;  // rad; the contraction reaches it in ~15 steps
/// The landing time t_E + t_F(phi) is a double of magnitude ~1e9 s (TDB from J2000), so u_L moves
/// in steps of omega_E x ulp(t) ~ 7.3e-5 rad/s x 1.2e-7 s ~ 9e-12 rad: a step of phi below
/// kFloorUlps of those that no longer shrinks is that rounding, not divergence, and the iteration
/// stops there. Seen with clang -O2 on one of 120 sampled near-parabolic entries
/// (models/landing_test): a 2-cycle of 8.25e-12 rad instead of a step under 1e-15.
constexpr double kFloorUlps = 4.0;
/// Newton steps of the iteration are taken while its residual exceeds this many floors
/// (~1e-9 rad at 1969 epochs): far above the rounding staircase of g, so that a Newton step
/// is not steered by it; the last ~2 steps are plain ones.
constexpr double kNewtonBandFloors = 30.0;
/// sin g below which no Newton step is taken (g' has 1 / sin g; the entry point within ~6 m of
/// the site's track point): plain steps converge there as well.
constexpr double kNewtonMinSin = 1e-6;
}  // namespace

double FlightTimeFromEntry(double phi_rad) {
  return (constants::kFlightTimeSlopeDaysPerRad * phi_rad + constants::kFlightTimeOffsetDays) *
         constants::kSecondsPerDay;
}

double FlightTimeSlope() {
  return constants::kFlightTimeSlopeDaysPerRad * constants::kSecondsPerDay;
}

LandingConditions EvaluateLanding(double t_entry, const Vector6d& entry_state,
                                  const EarthRotation& earth, const LandingSite& site) {
  const Vector3d r = entry_state.head<3>();
  const Vector3d v = entry_state.tail<3>();
  const Vector3d u_e = r.normalized();
  LandingConditions out;
  out.entry_time = t_entry;
  // Start from the site's angle at entry time. phi is the fixed point of
  // g(phi) = angle(u_E, u_L(t_E + t_F(phi))), with g' = -t_F' u_E . (omega K x u_L) / sin g
  // (d cos g = u_E . du_L, du_L/dt = omega K x u_L, u_L . du_L = 0), |g'| <= omega t_F' ~ 0.06.
  // Newton steps phi <- phi - (phi - g) / (1 - g') while the residual |g(phi) - phi| is well above
  // the rounding staircase of g, then plain steps phi <- g(phi): they end on the same fixed point
  // of the rounded g as the plain iteration alone (which needs ~13 steps instead of ~5).
  double phi = std::acos(std::clamp(u_e.dot(earth.SiteUnitGcrs(site, t_entry)), -1.0, 1.0));
  int it = 0;
  double last_change = std::numeric_limits<double>::infinity();
  for (; it < kMaxIterations; ++it) {
    const Vector3d u_l = earth.SiteUnitGcrs(site, t_entry + FlightTimeFromEntry(phi));
    // atan2 form of acos: accurate for small and near-pi angles.
    const double sin_g = u_e.cross(u_l).norm();
    const double g = std::atan2(sin_g, u_e.dot(u_l));
    const double change = std::abs(g - phi);
    if (change < kAngleTolerance) {
      phi = g;
      break;
    }
    const double t_land = std::abs(t_entry + FlightTimeFromEntry(g));
    const double floor = kFloorUlps * constants::kEarthRotationRate *
                         (std::nextafter(t_land, std::numeric_limits<double>::infinity()) - t_land);
    if (change < floor && change >= last_change) {
      phi = g;
      break;
    }
    last_change = change;
    if (change > kNewtonBandFloors * floor && sin_g > kNewtonMinSin) {
      const double g_prime = -FlightTimeSlope() * u_e.dot(earth.RotationRate(u_l)) / sin_g;
      phi -= (phi - g) / (1.0 - g_prime);
    } else {
      phi = g;
    }
  }
  if (it == kMaxIterations) {
    throw std::runtime_error("landing model: entry range angle iteration did not converge (phi = " +
                             std::to_string(phi) + " rad)");
  }
  out.iterations = it + 1;
  out.entry_range_angle = phi;
  out.flight_time = FlightTimeFromEntry(phi);
  out.landing_time = t_entry + out.flight_time;
  out.site_unit_gcrs = earth.SiteUnitGcrs(site, out.landing_time);
  const Vector3d n_a = r.cross(v).normalized();
  const Vector3d n_d = u_e.cross(out.site_unit_gcrs).normalized();
  out.inclination = std::atan2(n_a.cross(n_d).norm(), n_a.dot(n_d));
  const double cr = std::atan(std::tan(out.inclination) * std::sin(phi));
  const double side = n_a.dot(out.site_unit_gcrs) >= 0.0 ? 1.0 : -1.0;
  out.crossrange_km = side * cr * constants::kRadiusEarth;
  return out;
}

double TrackAzimuth(const Vector3d& n, const Vector3d& u, const Vector3d& pole) {
  const Vector3d east = pole.cross(u).normalized();
  const Vector3d north = u.cross(east);
  const Vector3d c = n.cross(u);
  return std::atan2(c.dot(east), c.dot(north));
}

}  // namespace lincov::models
