#pragma once
// Celestial-body angle observations of seed 001 (McLean & Cicolani 1965), App. B: the vehicle
// measures the subtense angle of the Earth or the Moon and the right ascension and declination of
// the body's centre. Frame: GCRS (equator and equinox of J2000), geocentric; units km, rad.
//
// Measurement vector z (3x1, rad):
//   z(0) = A     = 2 gamma, the full angle the body subtends, gamma = asin(R_body / rho),
//   z(1) = alpha = right ascension of the body centre seen from the vehicle, in [0, 2 pi),
//   z(2) = delta = declination of the body centre seen from the vehicle, in [-pi/2, pi/2],
// with d = r_body - r the vehicle-to-body vector (km, GCRS) and rho = |d|.
//
// Right ascension wraps at 0 / 2 pi: never subtract two measurement vectors directly, use
// MeasurementResidual() which brings the right-ascension difference into [-pi, pi).
//
// Example:
//   const AngleMeasurement m = ObserveBody(r_gcrs, Vector3d::Zero(), constants::kRadiusEarth);
//   // m.z, m.H (3x6, rad/km and rad/(km/s)), m.Q (3x3, rad^2) feed the filter update (C2).
#include "models/constants.h"
#include "models/types.h"

namespace lincov::models {

/// Which body the vehicle observes. kLarger picks, at each observation, the body that subtends
/// the larger angle. (Mirrors lincov::ObservedBody in lincov/scenario_config.h; models/ may not
/// include lincov/, so the caller converts.)
enum class BodyChoice { kEarth, kMoon, kLarger };

/// Observation error model of App. B: sigma = sqrt(base^2 + (coefficient * gamma)^2) arcsec, gamma
/// in arcsec; the same sigma for all three angles, uncorrelated: Q = sigma^2 I.
struct ObservationNoise {
  /// Error floor, arcsec (seed: sqrt(100) = 10). Must be >= 0.
  double base_sigma_arcsec{constants::kObservationBaseSigmaArcsec};
  /// Growth with gamma (half the subtense), dimensionless (seed: 0.001). Must be >= 0.
  double gamma_coefficient{constants::kObservationGammaCoefficient};
};

/// One predicted observation of a body and its linearisation.
struct AngleMeasurement {
  /// [subtense A = 2 gamma, right ascension in [0, 2 pi), declination], rad.
  Vector3d z;
  /// dz/dx, 3x6, x = [r (km); v (km/s)] of the vehicle, GCRS. Rows in rad/km for the position
  /// columns; the velocity columns are zero (the body position is given, not a function of x).
  Matrix36d H;
  /// Observation error covariance Q = sigma^2 I, 3x3, rad^2 (App. B).
  Matrix3d Q;
  /// Half the subtended angle, gamma = asin(R_body / rho), rad.
  double gamma_rad;
};

/// Half the angle the body subtends from the vehicle, gamma = asin(R_body / |r_body - r|), rad.
/// r_gcrs, r_body_gcrs: km, GCRS, geocentric (r_body = 0 for the Earth); radius_body_km > 0.
/// Throws std::domain_error if the vehicle is on or inside the body (rho <= R_body).
double HalfSubtense(const Vector3d& r_gcrs, const Vector3d& r_body_gcrs, double radius_body_km);

/// Standard deviation of each angle, rad, for half-subtense gamma_rad (App. B):
/// sigma = sqrt(base^2 + (coefficient * gamma_arcsec)^2) arcsec, converted to rad.
/// Throws std::invalid_argument on negative noise parameters or negative gamma.
double ObservationSigmaRad(double gamma_rad, const ObservationNoise& noise = {});

/// Predicted measurement z, its Jacobian H and covariance Q for a vehicle at r_gcrs (km, GCRS,
/// geocentric) observing a body of radius radius_body_km (km) centred at r_body_gcrs (km, GCRS,
/// geocentric; the zero vector for the Earth).
/// Throws std::domain_error if the vehicle is on or inside the body, or if the body centre lies
/// at a celestial pole as seen from the vehicle (declination +-90 deg, where the right ascension
/// and its derivative are undefined; "at the pole" means the equatorial component of d is below
/// machine epsilon times |d|, i.e. indistinguishable from round-off). Near (not at) a pole H is
/// exact but its right-ascension row grows as 1 / (rho cos(delta)).
AngleMeasurement ObserveBody(const Vector3d& r_gcrs, const Vector3d& r_body_gcrs,
                             double radius_body_km, const ObservationNoise& noise = {});

/// Resolves kLarger to the body (kEarth or kMoon) whose half-subtense gamma is larger from r_gcrs
/// (ties go to the Earth); kEarth and kMoon are returned unchanged. Positions km, GCRS, geocentric.
/// Radii are constants::kRadiusEarth and constants::kRadiusMoon.
BodyChoice ResolveBody(BodyChoice choice, const Vector3d& r_gcrs, const Vector3d& r_moon_gcrs);

/// ObserveBody for the body chosen by ResolveBody(choice, r_gcrs, r_moon_gcrs), with the Earth at
/// the origin and the Moon at r_moon_gcrs (km, GCRS, geocentric).
AngleMeasurement ObserveChosenBody(BodyChoice choice, const Vector3d& r_gcrs,
                                   const Vector3d& r_moon_gcrs, const ObservationNoise& noise = {});

/// z_a - z_b (rad) with the right-ascension component wrapped into [-pi, pi); subtense and
/// declination are plain differences. Use this for innovations and for finite differences.
Vector3d MeasurementResidual(const Vector3d& z_a, const Vector3d& z_b);

}  // namespace lincov::models
