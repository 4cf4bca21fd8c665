#include "transition/return_geometry.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "models/constants.h"
#include "models/landing.h"
#include "models/time_scales.h"
#include "transition/site_crossing.h"

namespace lincov::transition {
namespace {

namespace c = lincov::constants;

// Site-crossing scan: as transition/site_crossing (0.05 h steps resolve the Earth's rotation,
// 0.75 deg per step; phi in (0.05, 1.5) rad; fixed point contracting by ~0.06 per iteration;
// a phi jump above 0.1 rad between neighbours is a branch change; 0.01 rad/h prefers the crossing
// nearest the preferred epoch).
constexpr double kSiteStepH = 0.05;
constexpr double kPhiMin = 0.05, kPhiMax = 1.5;
constexpr int kPhiIterations = 30;
constexpr double kPhiContinuity = 0.1;
constexpr double kOffsetWeight = 0.01;
// Latitude scan and the reachable band: the latitude of a point of the carried plane moves with
// the Moon only (at most ~0.3 deg/h: the Moon's 13 deg/day times the sine of its orbit's
// inclination to the equator, <= 28.6 deg), so 0.25 h steps (< 0.1 deg) resolve it.
constexpr double kLatitudeStepH = 0.25;
// Fixed-point iterations geocentric -> geodetic latitude (the map differs from the identity by
// < 0.2 deg with slope ~1e-2: 6 iterations reach 1e-12 rad).
constexpr int kGeodeticIterations = 6;

Matrix3d MoonFrame(const models::EphemerisTable& eph, double t) {
  const models::BodyState m = eph.State(models::Body::kMoon, t);
  Matrix3d f;
  f.col(0) = m.r.normalized();
  f.col(2) = m.r.cross(m.v).normalized();
  f.col(1) = f.col(2).cross(f.col(0));
  return f;  // Moon frame -> GCRS
}

Vector3d PointAtRange(const CarriedEntry& e, double phi) {
  return std::cos(phi) * e.u_e + std::sin(phi) * e.n.cross(e.u_e);
}

double GeodeticFromGeocentric(double geocentric_rad) {
  double lat = geocentric_rad;
  for (int i = 0; i < kGeodeticIterations; ++i) {
    lat += geocentric_rad - models::LandingSite::FromGeodetic(lat, 0.0).geocentric_latitude_rad;
  }
  return lat;
}

std::string WindowText(const EpochWindow& w) {
  const std::string epoch = models::TdbSecondsToIso(w.guess_tdb, "UTC", 0);
  const double days = w.half_width_h / 24.0;
  std::string span;
  if (std::abs(days - 1.0) < 1e-9) {
    span = "1 day";
  } else if (days >= 1.0) {
    span = fmt::format("{:.1f} days", days);
  } else {
    span = fmt::format("{:.1f} h", w.half_width_h);
  }
  return fmt::format("for {} within \u00b1{} of {}", w.event, span, epoch);
}

}  // namespace

CarriedReturn CarryReturn(const models::EphemerisTable& ephemeris, double frame_time, double t_e,
                          const Vector6d& x_e, double base_offset_h) {
  const Matrix3d f = MoonFrame(ephemeris, frame_time);
  CarriedReturn out;
  out.frame_time = frame_time;
  out.entry_time = t_e;
  out.base_offset_h = base_offset_h;
  out.u_e_moon = f.transpose() * x_e.head<3>().normalized();
  out.n_moon = f.transpose() * x_e.head<3>().cross(x_e.tail<3>()).normalized();
  return out;
}

CarriedEntry CarriedAt(const CarriedReturn& carried, const models::EphemerisTable& ephemeris,
                       double offset_h) {
  const double shift = (offset_h - carried.base_offset_h) * c::kSecondsPerHour;
  const Matrix3d f = MoonFrame(ephemeris, carried.frame_time + shift);
  CarriedEntry e;
  e.entry_time = carried.entry_time + shift;
  e.u_e = f * carried.u_e_moon;
  e.n = f * carried.n_moon;
  return e;
}

std::optional<CarriedCrossing> ScanCarriedSiteCrossing(
    const CarriedReturn& carried, const models::EphemerisTable& ephemeris,
    const models::EarthRotation& earth, const models::LandingSite& site, const EpochWindow& window,
    double phi_guess_rad, double prefer_offset_h) {
  double best_score = std::numeric_limits<double>::infinity();
  CarriedCrossing best;
  double prev_f = 0.0, prev_phi = 0.0;
  bool have_prev = false;
  const int steps = static_cast<int>(std::floor(2.0 * window.half_width_h / kSiteStepH));
  for (int k = 0; k <= steps; ++k) {
    const double off = -window.half_width_h + k * kSiteStepH;
    const CarriedEntry e = CarriedAt(carried, ephemeris, off);
    double phi = phi_guess_rad;
    Vector3d u_l;
    for (int it = 0; it < kPhiIterations; ++it) {
      u_l = earth.SiteUnitGcrs(site, e.entry_time + models::FlightTimeFromEntry(phi));
      phi = SignedPlaneAngle(e.u_e, u_l, e.n);
      if (phi < 0.0) phi += 2.0 * c::kPi;
    }
    const double f = e.n.dot(u_l);
    if (have_prev && (prev_f <= 0.0) != (f <= 0.0) && phi > kPhiMin && phi < kPhiMax &&
        std::abs(phi - prev_phi) < kPhiContinuity) {
      const double root = off - kSiteStepH * f / (f - prev_f);
      const double score =
          std::abs(phi - phi_guess_rad) + kOffsetWeight * std::abs(root - prefer_offset_h);
      if (score < best_score) {
        best_score = score;
        best = {root, phi};
      }
    }
    prev_f = f;
    prev_phi = phi;
    have_prev = true;
  }
  if (!std::isfinite(best_score)) return std::nullopt;
  return best;
}

std::optional<double> ScanLatitudeCrossing(const CarriedReturn& carried,
                                           const models::EphemerisTable& ephemeris,
                                           const Vector3d& pole, double geocentric_latitude_rad,
                                           double phi_rad, const EpochWindow& window,
                                           double prefer_offset_h) {
  std::optional<double> best;
  double prev_f = 0.0;
  const int steps = static_cast<int>(std::floor(2.0 * window.half_width_h / kLatitudeStepH));
  for (int k = 0; k <= steps; ++k) {
    const double off = -window.half_width_h + k * kLatitudeStepH;
    const CarriedEntry e = CarriedAt(carried, ephemeris, off);
    const double f = std::asin(std::clamp(pole.dot(PointAtRange(e, phi_rad)), -1.0, 1.0)) -
                     geocentric_latitude_rad;
    if (k > 0 && (prev_f <= 0.0) != (f <= 0.0)) {
      const double root = off - kLatitudeStepH * f / (f - prev_f);
      if (!best || std::abs(root - prefer_offset_h) < std::abs(*best - prefer_offset_h)) {
        best = root;
      }
    }
    prev_f = f;
  }
  return best;
}

double LongitudeAtRange(const CarriedEntry& entry, const models::EarthRotation& earth,
                        double phi_rad) {
  const double t_l = entry.entry_time + models::FlightTimeFromEntry(phi_rad);
  const Vector3d u_itrs = earth.ItrsToGcrs(t_l).transpose() * PointAtRange(entry, phi_rad);
  return std::atan2(u_itrs.y(), u_itrs.x());
}

void ThrowUnreachable(const CarriedReturn& carried, const models::EphemerisTable& ephemeris,
                      const Vector3d& pole, const models::LandingSite& site,
                      const EpochWindow& window, const std::string& angle_name,
                      std::optional<double> requested_angle_rad, double angle_shift_rad) {
  // Largest latitude under the plane (its inclination to the equator, folded to [0, 90] deg)
  // and the angles at which it crosses the site's latitude: with a = K.u_e, b = K.(n x u_e),
  // a cos(phi) + b sin(phi) = sin(D_L), roots phi in (0, pi).
  double max_incl = 0.0;
  // Branch 0: the plane crosses the latitude northbound (phi0 - d), branch 1: southbound.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::array<double, 2> lo = {kInf, kInf}, hi = {-kInf, -kInf};
  const double s = std::sin(site.geocentric_latitude_rad);
  const int steps = static_cast<int>(std::floor(2.0 * window.half_width_h / kLatitudeStepH));
  for (int k = 0; k <= steps; ++k) {
    const CarriedEntry e = CarriedAt(carried, ephemeris, -window.half_width_h + k * kLatitudeStepH);
    max_incl = std::max(max_incl, std::acos(std::min(1.0, std::abs(e.n.dot(pole)))));
    const double a = pole.dot(e.u_e), b = pole.dot(e.n.cross(e.u_e));
    const double r = std::hypot(a, b);
    if (std::abs(s) > r) continue;
    const double phi0 = std::atan2(b, a), d = std::acos(s / r);
    for (int branch = 0; branch < 2; ++branch) {
      const double phi = std::remainder(branch == 0 ? phi0 - d : phi0 + d, 2.0 * c::kPi);
      if (phi <= 0.0) continue;  // (0, pi): ahead of the entry point
      lo[branch] = std::min(lo[branch], phi - angle_shift_rad);
      hi[branch] = std::max(hi[branch], phi - angle_shift_rad);
    }
  }
  const double band_deg = GeodeticFromGeocentric(max_incl) * c::kRadToDeg;
  const double lat_deg = site.geodetic_latitude_rad * c::kRadToDeg;
  const std::string where = WindowText(window);
  if (!std::isfinite(lo[0]) && !std::isfinite(lo[1])) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    throw UnreachableGeometry(
        fmt::format("latitude {:.1f} deg is not reachable: {} the return plane reaches latitudes "
                    "within \u00b1{:.1f} deg; try a latitude in that band or another epoch guess",
                    lat_deg, where, band_deg),
        band_deg, nan, nan);
  }
  std::string ranges;
  const char* direction[2] = {"northbound", "southbound"};
  for (int branch = 0; branch < 2; ++branch) {
    if (!std::isfinite(lo[branch])) continue;
    if (!ranges.empty()) ranges += " or ";
    ranges += fmt::format("between {:.3f} and {:.3f} rad ({})", lo[branch], hi[branch],
                          direction[branch]);
  }
  const std::string range = fmt::format("{} the return plane crosses latitude {:.1f} deg at {} {}",
                                        where, lat_deg, angle_name, ranges);
  const double angle_lo = std::min(lo[0], lo[1]), angle_hi = std::max(hi[0], hi[1]);
  if (requested_angle_rad) {
    throw UnreachableGeometry(
        fmt::format("{} {:.3f} rad is not reachable at latitude {:.1f} deg: {}; try a value in "
                    "that range, another latitude or another epoch guess",
                    angle_name, *requested_angle_rad, lat_deg, range),
        band_deg, angle_lo, angle_hi);
  }
  throw UnreachableGeometry(
      fmt::format("the landing site (latitude {:.1f} deg, longitude {:.2f} deg) is not reachable: "
                  "{} (the targeting accepts {:.2f} to {:.2f} rad); try a wider epoch window, "
                  "another site or another epoch guess",
                  lat_deg, site.east_longitude_rad * c::kRadToDeg, range, kPhiMin - angle_shift_rad,
                  kPhiMax - angle_shift_rad),
      band_deg, angle_lo, angle_hi);
}

}  // namespace lincov::transition
