#include "models/approach_guidance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "models/constants.h"

namespace lincov::models {
namespace {

/// The orbit-plane triad (r_hat, t_hat, h_hat) of x; throws if r or h vanishes.
void Triad(const Vector6d& x, Vector3d* r_hat, Vector3d* t_hat, Vector3d* h_hat) {
  const Vector3d r = x.head<3>(), v = x.tail<3>();
  const Vector3d h = r.cross(v);
  if (r.norm() == 0.0 || h.norm() == 0.0) {
    throw std::invalid_argument("approach guidance: zero position or angular momentum");
  }
  *r_hat = r.normalized();
  *h_hat = h.normalized();
  *t_hat = h_hat->cross(*r_hat);
}

}  // namespace

Vector3d DeviationDirection(const Vector6d& x_nominal, double theta_n, double delta_n) {
  Vector3d r_hat, t_hat, h_hat;
  Triad(x_nominal, &r_hat, &t_hat, &h_hat);
  return std::cos(theta_n) * (-r_hat) +
         std::sin(theta_n) * (std::cos(delta_n) * t_hat + std::sin(delta_n) * h_hat);
}

double DeviationFromPositions(const Vector3d& l, const Vector3d& r_actual,
                              const Vector3d& r_nominal) {
  return l.dot(r_actual - r_nominal);
}

double StarToBodyAngle(const Vector3d& l, const Vector3d& r) {
  // atan2 form: accurate at 0, 90 and 180 deg alike.
  const Vector3d los = -r;
  return std::atan2(l.cross(los).norm(), l.dot(los));
}

double DeviationFromAngle(double theta_a, double r_a, double theta_n, double r_n) {
  return r_n * std::cos(theta_n) - r_a * std::cos(theta_a);
}

double SubstituteStarAngle(double theta_m_measured, double theta_m_nominal, double theta_n) {
  return theta_m_measured - (theta_m_nominal - theta_n);
}

Vector3d RotateIntoStarPlane(const Vector3d& r_nominal, const Vector3d& l, const Vector3d& s) {
  const Vector3d axis = r_nominal.normalized();
  const Vector3d s_perp = s - s.dot(axis) * axis;
  if (s_perp.norm() <= 1e-12 * s.norm()) {
    throw std::invalid_argument("RotateIntoStarPlane: star direction parallel to r_nominal");
  }
  const Vector3d ln = l.normalized();
  const double along = ln.dot(axis);
  const double across = (ln - along * axis).norm();
  return along * axis + across * s_perp.normalized();
}

double SigmaDeviation(double theta, double r, double sigma_r, double sigma_theta) {
  return std::hypot(std::cos(theta) * sigma_r, r * std::sin(theta) * sigma_theta);
}

double SigmaRangeSubtended(double r, double body_radius, double sigma_radius, double sigma_alpha) {
  return r / body_radius * std::hypot(sigma_radius, r * sigma_alpha);
}

double FlightPathAngle(const Vector6d& x) {
  const Vector3d r = x.head<3>(), v = x.tail<3>();
  // atan2 of the radial and horizontal speeds: no loss near +/-90 deg.
  return std::atan2(r.dot(v) / r.norm(), r.cross(v).norm() / r.norm());
}

Vector3d ImpulseDirection(const Vector6d& x, double lambda) {
  const Vector3d v_hat = x.tail<3>().normalized();
  const Vector3d h_hat = x.head<3>().cross(x.tail<3>()).normalized();
  return std::cos(lambda) * v_hat + std::sin(lambda) * v_hat.cross(h_hat);
}

ApproachDeltaV ApproachDeltaVEq3(double r, double v, double gamma, double lambda, double r_p_target,
                                 double mu) {
  const double rp = r_p_target;
  const double cgl = std::cos(gamma + lambda);
  const double denom = rp * rp - r * r * cgl * cgl;
  const double first = v * (r * r * std::cos(gamma) * cgl - rp * rp * std::cos(lambda));
  const double sl = std::sin(lambda);
  const double disc = (r * r - rp * rp) * v * v * sl * sl +
                      (r * r * cgl * cgl - rp * rp) * (2.0 * mu / rp - 2.0 * mu / r);
  ApproachDeltaV out;
  if (!(disc >= 0.0)) {
    out.plus = out.minus = out.lesser = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  const double root = rp * std::sqrt(disc);
  out.real = true;
  out.plus = (first + root) / denom;
  out.minus = (first - root) / denom;
  out.lesser = std::abs(out.plus) <= std::abs(out.minus) ? out.plus : out.minus;
  return out;
}

ApproachDeltaV ApproachDeltaVEq3(const Vector6d& x, double lambda, double r_p_target, double mu) {
  return ApproachDeltaVEq3(x.head<3>().norm(), x.tail<3>().norm(), FlightPathAngle(x), lambda,
                           r_p_target, mu);
}

double Inclination(const Vector6d& x) {
  const Vector3d h = x.head<3>().cross(x.tail<3>());
  return std::atan2(std::hypot(h.x(), h.y()), h.z());
}

double NodeLongitude(const Vector6d& x) {
  const Vector3d h = x.head<3>().cross(x.tail<3>());
  // Ascending node along z x h = (-h_y, h_x, 0).
  return std::atan2(h.x(), -h.y());
}

double NodeShiftPerInclination(double inclination, double xi_inf) {
  const double t = std::tan(xi_inf) / std::tan(inclination);
  const double s = std::sin(inclination);
  return std::tan(xi_inf) / (std::sqrt(1.0 - t * t) * s * s);
}

PlaneChange PlaneChangeDeltaV(double v1, double phi) {
  PlaneChange pc;
  const double half = std::sin(0.5 * phi);
  pc.dv = 2.0 * v1 * std::abs(half);
  // sin(phi) / (2 sin(phi/2)) = cos(phi/2): beta = 90 deg - phi/2, its phi -> 0 limit 90 deg.
  pc.beta = half == 0.0 ? 0.5 * constants::kPi
                        : std::asin(std::clamp(std::sin(phi) / (2.0 * half), -1.0, 1.0));
  return pc;
}

double RangeSigmaMeasuringB(double a, double b, double r_m, double r_em, double sigma_a,
                            double sigma_b) {
  return std::hypot(r_m / std::sin(a) * sigma_a,
                    r_em * (std::cos(b) / std::tan(a) - std::sin(b)) * sigma_b);
}

double RangeSigmaMeasuringC(double a, double c, double r_e, double sigma_a, double sigma_c) {
  return std::hypot(r_e / std::tan(a) * sigma_a, r_e / std::tan(c) * sigma_c);
}

RangeTriangle SolveRangeTriangle(double r_e, double r_eb, double b) {
  RangeTriangle t;
  t.r_b = std::sqrt(r_e * r_e + r_eb * r_eb - 2.0 * r_e * r_eb * std::cos(b));  // law of cosines
  // Angle at the vehicle between the lines to the Earth and to the body: atan2 form of the
  // sine/cosine laws (well conditioned for small A).
  t.a = std::atan2(r_eb * std::sin(b), r_e - r_eb * std::cos(b));
  t.c = constants::kPi - t.a - b;
  return t;
}

}  // namespace lincov::models
