#pragma once
// Star-horizon sextant sightings for the circumlunar scenario of seed 000 (Levine 1963, Table 1
// "SYSTEM ERRORS"; the navigation of Battin's "A Statistical Optimizing Navigation Procedure for
// Space Flight", which the memo assumes): the navigator measures the angle between a star and
// the lit horizon (limb) of the nearer body, on the side of the body facing the star.
//
//   d = r_body - r (km, GCRS), rho = |d|, u_b = d / rho, gamma = asin(R / rho),
//   theta = acos(s . u_b) - gamma       (rad; s the unit star direction, GCRS J2000),
//   sigma^2 = sigma_sextant^2 + (sigma_horizon / (rho cos gamma))^2
//                                                     (Table 1: 10", 1 mi Earth, 0.5 mi Moon)
// The horizon error sigma_horizon (km) is the uncertainty in the height of the horizon the
// navigator sights, seen from the range to the horizon, the tangent distance rho cos(gamma)
// (a height change dh moves gamma = asin(R / rho) by dh / (rho cos gamma)). H = d theta / d[r; v]
// (1x6, rad/km; velocity columns 0):
//   d theta / d r = w^T / rho - R / (rho^2 cos gamma) u_b^T,  w = unit(s - (s.u_b) u_b).
#include <string>
#include <vector>

#include "models/types.h"

namespace lincov::models {

/// A navigation star: name and unit direction (GCRS ~ ICRS J2000; proper motion neglected: < 1"
/// over decades for these stars, far below the 10" sextant error).
struct NavigationStar {
  std::string name;
  Vector3d u_gcrs{Vector3d::UnitX()};
};

/// 24 bright, well-spread navigation stars (J2000 right ascension and declination from the
/// Hipparcos catalogue, rounded to 0.001 deg).
const std::vector<NavigationStar>& NavigationStars();

/// One sighting's geometry and linearisation.
struct StarHorizonMeasurement {
  double theta{0.0};                         ///< star-horizon angle, rad
  RowVector6d H{RowVector6d::Zero()};        ///< d theta / d [r; v], rad/km (velocity columns zero)
  double sigma{0.0};                         ///< 1 sigma of theta, rad
  double gamma{0.0};                         ///< apparent angular radius of the body, rad
  Vector3d horizon_point{Vector3d::Zero()};  ///< sighted limb point, km, GCRS
};

/// The measurement of star s (unit, GCRS) against the horizon of a body of radius radius_km at
/// r_body (km, GCRS) from the vehicle at r (km, GCRS); sextant_sigma_rad and horizon_sigma_km as
/// in the file comment. @throws std::domain_error if the vehicle is inside the body or the star
/// is (anti)parallel to the body direction (the limb point is undefined).
StarHorizonMeasurement MeasureStarHorizon(const Vector3d& r, const Vector3d& r_body,
                                          double radius_km, const Vector3d& star,
                                          double sextant_sigma_rad, double horizon_sigma_km);

/// Whether a sighting is usable: star-horizon angle within [min_angle, max_angle] (rad), the
/// star at least min_sun_angle (rad) from the Sun direction u_sun (unit, from the vehicle), and
/// the sighted limb point sunlit (its outward normal has a positive component along the
/// body-to-Sun direction, taken as u_sun: the Sun is 400x farther than the Moon).
bool SightingUsable(const StarHorizonMeasurement& m, const Vector3d& r_body, const Vector3d& star,
                    const Vector3d& u_sun, double min_angle, double max_angle,
                    double min_sun_angle);

}  // namespace lincov::models
