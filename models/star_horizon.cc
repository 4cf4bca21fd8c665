#include "models/star_horizon.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "models/constants.h"

namespace lincov::models {
namespace {

namespace c = lincov::constants;

struct StarEntry {
  const char* name;
  double ra_deg;
  double dec_deg;
};

// J2000 (Hipparcos) positions, deg.
constexpr StarEntry kStars[] = {
    {"Sirius", 101.287, -16.716}, {"Canopus", 95.988, -52.696},  {"Arcturus", 213.915, 19.182},
    {"Vega", 279.235, 38.784},    {"Capella", 79.172, 45.998},   {"Rigel", 78.634, -8.202},
    {"Procyon", 114.825, 5.225},  {"Achernar", 24.429, -57.237}, {"Betelgeuse", 88.793, 7.407},
    {"Altair", 297.696, 8.868},   {"Aldebaran", 68.980, 16.509}, {"Antares", 247.352, -26.432},
    {"Spica", 201.298, -11.161},  {"Pollux", 116.329, 28.026},   {"Fomalhaut", 344.413, -29.622},
    {"Deneb", 310.358, 45.280},   {"Regulus", 152.093, 11.967},  {"Acrux", 186.650, -63.099},
    {"Polaris", 37.955, 89.264},  {"Peacock", 306.412, -56.735}, {"Alphard", 141.897, -8.659},
    {"Hamal", 31.793, 23.463},    {"Nunki", 283.816, -26.297},   {"Rasalhague", 263.734, 12.560},
};

}  // namespace

const std::vector<NavigationStar>& NavigationStars() {
  static const std::vector<NavigationStar> stars = [] {
    std::vector<NavigationStar> out;
    for (const StarEntry& e : kStars) {
      const double a = e.ra_deg * c::kDegToRad;
      const double d = e.dec_deg * c::kDegToRad;
      out.push_back(
          {e.name, Vector3d(std::cos(d) * std::cos(a), std::cos(d) * std::sin(a), std::sin(d))});
    }
    return out;
  }();
  return stars;
}

StarHorizonMeasurement MeasureStarHorizon(const Vector3d& r, const Vector3d& r_body,
                                          double radius_km, const Vector3d& star,
                                          double sextant_sigma_rad, double horizon_sigma_km) {
  const Vector3d d = r_body - r;
  const double rho = d.norm();
  if (!(rho > radius_km)) throw std::domain_error("star-horizon sighting from inside the body");
  const Vector3d u_b = d / rho;
  const Vector3d s = star.normalized();
  const double cos_psi = std::clamp(s.dot(u_b), -1.0, 1.0);
  const Vector3d w_raw = s - cos_psi * u_b;
  const double sin_psi = w_raw.norm();
  // Below ~1e-12 rad the limb point (and theta's gradient) are undefined to working precision.
  constexpr double kMinSeparation = 1e-12;
  if (sin_psi < kMinSeparation) {
    throw std::domain_error("star-horizon sighting: star along the body direction");
  }
  const Vector3d w = w_raw / sin_psi;
  StarHorizonMeasurement m;
  m.gamma = std::asin(radius_km / rho);
  m.theta = std::atan2(sin_psi, cos_psi) - m.gamma;
  const double cos_g = std::cos(m.gamma);
  m.H.head<3>() = w.transpose() / rho - radius_km / (rho * rho * cos_g) * u_b.transpose();
  // The horizon's height error seen from the tangent distance rho cos(gamma) (Table 1's "horizon"
  // over the range to the horizon): d gamma = dh / (rho cos gamma); near the Moon (150 km,
  // cos gamma = 0.39) this is 2.6x the error over the range to the centre.
  const double horizon_angle = horizon_sigma_km / (rho * std::cos(m.gamma));
  m.sigma = std::sqrt(sextant_sigma_rad * sextant_sigma_rad + horizon_angle * horizon_angle);
  // Limb point: along the tangent ray at angle gamma from u_b towards the star, at the tangent
  // distance rho cos(gamma).
  const Vector3d l = cos_g * u_b + std::sin(m.gamma) * w;
  m.horizon_point = r + rho * cos_g * l;
  return m;
}

bool SightingUsable(const StarHorizonMeasurement& m, const Vector3d& r_body, const Vector3d& star,
                    const Vector3d& u_sun, double min_angle, double max_angle,
                    double min_sun_angle) {
  if (m.theta < min_angle || m.theta > max_angle) return false;
  if (star.normalized().dot(u_sun.normalized()) > std::cos(min_sun_angle)) return false;
  return (m.horizon_point - r_body).dot(u_sun) > 0.0;
}

}  // namespace lincov::models
