#include "models/observation.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace lincov::models {
namespace {

constexpr double kTwoPi = 2.0 * constants::kPi;

std::string FormatVector(const Vector3d& v) {
  std::ostringstream os;
  os.precision(12);
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

void ThrowIfInsideBody(double rho, double radius_body_km, const Vector3d& r_gcrs,
                       const Vector3d& r_body_gcrs) {
  if (!(radius_body_km > 0.0)) {
    std::ostringstream os;
    os << "body radius must be positive, got " << radius_body_km << " km";
    throw std::invalid_argument(os.str());
  }
  if (!(rho > radius_body_km)) {
    std::ostringstream os;
    os << "vehicle at " << FormatVector(r_gcrs) << " km is on or inside the body of radius "
       << radius_body_km << " km centred at " << FormatVector(r_body_gcrs) << " km (distance "
       << rho << " km): the subtense angle is undefined";
    throw std::domain_error(os.str());
  }
}

}  // namespace

double HalfSubtense(const Vector3d& r_gcrs, const Vector3d& r_body_gcrs, double radius_body_km) {
  const double rho = (r_body_gcrs - r_gcrs).norm();
  ThrowIfInsideBody(rho, radius_body_km, r_gcrs, r_body_gcrs);
  return std::asin(radius_body_km / rho);
}

double ObservationSigmaRad(double gamma_rad, const ObservationNoise& noise) {
  if (!(noise.base_sigma_arcsec >= 0.0) || !(noise.gamma_coefficient >= 0.0) ||
      !(gamma_rad >= 0.0)) {
    std::ostringstream os;
    os << "observation noise needs base_sigma_arcsec >= 0, gamma_coefficient >= 0, gamma >= 0; got "
       << noise.base_sigma_arcsec << ", " << noise.gamma_coefficient << ", " << gamma_rad << " rad";
    throw std::invalid_argument(os.str());
  }
  const double gamma_arcsec = gamma_rad / constants::kArcsecToRad;
  const double sigma_arcsec =
      std::hypot(noise.base_sigma_arcsec, noise.gamma_coefficient * gamma_arcsec);
  return sigma_arcsec * constants::kArcsecToRad;
}

AngleMeasurement ObserveBody(const Vector3d& r_gcrs, const Vector3d& r_body_gcrs,
                             double radius_body_km, const ObservationNoise& noise) {
  const Vector3d d = r_body_gcrs - r_gcrs;  // vehicle -> body centre, km, GCRS
  const double rho2 = d.squaredNorm();
  const double rho = std::sqrt(rho2);
  ThrowIfInsideBody(rho, radius_body_km, r_gcrs, r_body_gcrs);
  const double rxy2 = d.x() * d.x() + d.y() * d.y();
  const double rxy = std::sqrt(rxy2);
  if (!(rxy > std::numeric_limits<double>::epsilon() * rho)) {
    std::ostringstream os;
    os << "body centre at " << FormatVector(r_body_gcrs) << " km seen from " << FormatVector(r_gcrs)
       << " km lies at a celestial pole (declination +-90 deg): right ascension and its "
          "derivative are undefined";
    throw std::domain_error(os.str());
  }

  AngleMeasurement m;
  m.gamma_rad = std::asin(radius_body_km / rho);

  double alpha = std::atan2(d.y(), d.x());  // (-pi, pi]
  if (alpha < 0.0) {
    alpha += kTwoPi;
    if (alpha >= kTwoPi) alpha = 0.0;  // -tiny + 2 pi rounds to 2 pi
  }
  m.z << 2.0 * m.gamma_rad, alpha, std::atan2(d.z(), rxy);

  // Partials with respect to d; dd/dr = -I, dd/dv = 0.
  // dA/dd = 2 dgamma/drho * d^T / rho, dgamma/drho = -R / (rho sqrt(rho^2 - R^2)).
  const double sqrt_rho2_minus_r2 = std::sqrt((rho - radius_body_km) * (rho + radius_body_km));
  const Eigen::RowVector3d dA_dd =
      (-2.0 * radius_body_km / (rho2 * sqrt_rho2_minus_r2)) * d.transpose();
  const Eigen::RowVector3d dalpha_dd(-d.y() / rxy2, d.x() / rxy2, 0.0);
  const Eigen::RowVector3d ddelta_dd =
      Eigen::RowVector3d(-d.x() * d.z(), -d.y() * d.z(), rxy2) / (rho2 * rxy);
  m.H.setZero();
  m.H.block<1, 3>(0, 0) = -dA_dd;
  m.H.block<1, 3>(1, 0) = -dalpha_dd;
  m.H.block<1, 3>(2, 0) = -ddelta_dd;

  const double sigma = ObservationSigmaRad(m.gamma_rad, noise);
  m.Q = sigma * sigma * Matrix3d::Identity();
  return m;
}

BodyChoice ResolveBody(BodyChoice choice, const Vector3d& r_gcrs, const Vector3d& r_moon_gcrs) {
  if (choice != BodyChoice::kLarger) return choice;
  const double gamma_earth = HalfSubtense(r_gcrs, Vector3d::Zero(), constants::kRadiusEarth);
  const double gamma_moon = HalfSubtense(r_gcrs, r_moon_gcrs, constants::kRadiusMoon);
  return gamma_moon > gamma_earth ? BodyChoice::kMoon : BodyChoice::kEarth;
}

AngleMeasurement ObserveChosenBody(BodyChoice choice, const Vector3d& r_gcrs,
                                   const Vector3d& r_moon_gcrs, const ObservationNoise& noise) {
  if (ResolveBody(choice, r_gcrs, r_moon_gcrs) == BodyChoice::kMoon) {
    return ObserveBody(r_gcrs, r_moon_gcrs, constants::kRadiusMoon, noise);
  }
  return ObserveBody(r_gcrs, Vector3d::Zero(), constants::kRadiusEarth, noise);
}

Vector3d MeasurementResidual(const Vector3d& z_a, const Vector3d& z_b) {
  Vector3d diff = z_a - z_b;
  diff(1) -= kTwoPi * std::floor((diff(1) + constants::kPi) / kTwoPi);
  return diff;
}

}  // namespace lincov::models
