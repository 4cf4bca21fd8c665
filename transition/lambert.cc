#include "transition/lambert.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "models/constants.h"

namespace lincov::transition {
namespace {

using constants::kPi;

/// Householder iterations stop when x moves by less than this (x is O(1); T(x) is smooth there,
/// so 1e-13 in x is ~1e-13 relative in time of flight, four orders below the 1e-9 the tests ask).
constexpr double kXTolerance = 1e-13;
/// Iteration limit: Izzo reports 2-3 iterations for 1e-13 from his initial guess; 50 only guards
/// against a pathological input.
constexpr int kMaxIterations = 50;
/// Battin's series replaces the closed form of T(x) for sqrt(0.6) < x < sqrt(1.4) (Izzo 2015,
/// sec. 2: the closed form loses digits to cancellation near the parabola x = 1).
constexpr double kBattinLow = 0.7745966692414834;   // sqrt(0.6)
constexpr double kBattinHigh = 1.1832159566199232;  // sqrt(1.4)
/// Terms of the hypergeometric series before giving up (|z| < 0.2 in the band above, so ~25 terms
/// reach machine precision).
constexpr int kMaxSeriesTerms = 200;
/// Within |1 - x^2| <= kParabolicBand the analytic derivatives (Izzo eqs. 22, each divided by
/// 1 - x^2) lose digits (relative error ~ eps / |1 - x^2|); there a central difference of step
/// kParabolicStep is used instead (truncation ~ h^2 T''' ~ 1e-10 relative, round-off ~ eps / h
/// ~ 2e-11): Newton still converges, to the same x tolerance.
constexpr double kParabolicBand = 1e-3;
constexpr double kParabolicStep = 1e-5;

/// Gauss hypergeometric 2F1(3, 1; 5/2; z), |z| < 1, by its series (Battin 1999, eq. 7.xx as used
/// by Izzo 2015 eq. 20).
double Hyp2F1b(double z) {
  double sum = 1.0, term = 1.0;
  for (int k = 0; k < kMaxSeriesTerms; ++k) {
    term *= (3.0 + k) * (1.0 + k) / (2.5 + k) * z / (k + 1.0);
    const double next = sum + term;
    if (next == sum) return sum;
    sum = next;
  }
  return sum;
}

double ComputeY(double x, double lambda) {
  return std::sqrt(1.0 - lambda * lambda * (1.0 - x * x));
}

double TimeOfFlightY(double x, double y, double lambda) {
  if (x > kBattinLow && x < kBattinHigh) {
    const double eta = y - lambda * x;
    const double s1 = 0.5 * (1.0 - lambda - x * eta);
    const double q = 4.0 / 3.0 * Hyp2F1b(s1);
    return 0.5 * (eta * eta * eta * q + 4.0 * lambda * eta);
  }
  const double one_minus_x2 = 1.0 - x * x;
  double psi;
  if (x < 1.0) {
    psi = std::acos(std::clamp(x * y + lambda * one_minus_x2, -1.0, 1.0));
  } else {
    psi = std::asinh((y - x * lambda) * std::sqrt(x * x - 1.0));
  }
  return (psi / std::sqrt(std::abs(one_minus_x2)) - x + lambda * y) / one_minus_x2;
}

/// Initial guess of x for zero revolutions (Izzo 2015, eqs. 30).
double InitialGuess(double t, double lambda) {
  const double t0 = std::acos(lambda) + lambda * std::sqrt(1.0 - lambda * lambda);  // T(x = 0)
  const double t1 = 2.0 * (1.0 - lambda * lambda * lambda) / 3.0;                   // T(x = 1)
  if (t >= t0) return std::pow(t0 / t, 2.0 / 3.0) - 1.0;
  if (t < t1) return 2.5 * t1 / t * (t1 - t) / (1.0 - std::pow(lambda, 5)) + 1.0;
  return std::exp(std::log(2.0) * std::log(t / t0) / std::log(t1 / t0)) - 1.0;
}

/// Solves for x with Householder's quartic method (Izzo 2015, eqs. 22 for the derivatives).
double SolveX(double t_target, double lambda, int* iterations) {
  double x = InitialGuess(t_target, lambda);
  const double l2 = lambda * lambda, l3 = l2 * lambda, l5 = l3 * l2;
  for (int it = 1; it <= kMaxIterations; ++it) {
    const double y = ComputeY(x, lambda);
    const double t = TimeOfFlightY(x, y, lambda);
    const double f = t - t_target;
    const double d = 1.0 - x * x;
    double step;
    if (std::abs(d) > kParabolicBand) {
      const double dt = (3.0 * t * x - 2.0 + 2.0 * l3 * x / y) / d;
      const double ddt = (3.0 * t + 5.0 * x * dt + 2.0 * (1.0 - l2) * l3 / (y * y * y)) / d;
      const double dddt =
          (7.0 * x * ddt + 8.0 * dt - 6.0 * (1.0 - l2) * l5 * x / std::pow(y, 5)) / d;
      step = f * (dt * dt - f * ddt / 2.0) / (dt * (dt * dt - f * ddt) + dddt * f * f / 6.0);
    } else {
      // Eqs. (22) divide by 1 - x^2: at the parabola use Newton with a central difference of
      // T (smooth there: Battin's series), which converges as fast as the difference is exact.
      const double dt =
          (TimeOfFlightY(x + kParabolicStep, ComputeY(x + kParabolicStep, lambda), lambda) -
           TimeOfFlightY(x - kParabolicStep, ComputeY(x - kParabolicStep, lambda), lambda)) /
          (2.0 * kParabolicStep);
      step = f / dt;
    }
    const double x_new = x - step;
    if (!std::isfinite(x_new)) break;
    if (std::abs(x_new - x) < kXTolerance) {
      *iterations = it;
      return x_new;
    }
    x = x_new;
  }
  throw std::runtime_error(fmt::format(
      "Lambert (Izzo): no convergence in {} iterations (lambda {:.17g}, T {:.17g}, last x {:.17g})",
      kMaxIterations, lambda, t_target, x));
}

void CheckInputs(const Vector3d& r1, const Vector3d& r2, double tof, double mu) {
  if (!(tof > 0.0) || !std::isfinite(tof)) {
    throw std::invalid_argument(
        fmt::format("Lambert: time of flight must be > 0 s, found {}", tof));
  }
  if (!(mu > 0.0) || !std::isfinite(mu)) {
    throw std::invalid_argument(fmt::format("Lambert: mu must be > 0, found {}", mu));
  }
  if (!r1.allFinite() || !r2.allFinite() || r1.norm() == 0.0 || r2.norm() == 0.0) {
    throw std::invalid_argument("Lambert: positions must be finite and non-zero");
  }
}

/// The solution given the unit angular-momentum direction i_h (perpendicular to r1 and r2) and
/// the transfer angle dtheta in (0, 2 pi) in the sense of motion about i_h.
LambertSolution SolveInPlane(const Vector3d& r1, const Vector3d& r2, double tof, double mu,
                             const Vector3d& i_h, double dtheta) {
  const double r1n = r1.norm(), r2n = r2.norm();
  const double c = (r2 - r1).norm();
  const double s = 0.5 * (r1n + r2n + c);
  // Izzo 2015 eq. (2) in the form lambda = sqrt(r1 r2) cos(dtheta/2) / s, which has no
  // cancellation near 180 deg (where 1 - c/s -> 0) and carries the sign of the long way.
  const double lambda = std::clamp(std::sqrt(r1n * r2n) * std::cos(0.5 * dtheta) / s, -1.0, 1.0);
  const Vector3d i_r1 = r1 / r1n, i_r2 = r2 / r2n;
  const Vector3d i_t1 = i_h.cross(i_r1), i_t2 = i_h.cross(i_r2);
  const double t_target = std::sqrt(2.0 * mu / (s * s * s)) * tof;

  LambertSolution sol;
  sol.x = SolveX(t_target, lambda, &sol.iterations);
  sol.transfer_angle = dtheta;
  const double y = ComputeY(sol.x, lambda);
  const double gamma = std::sqrt(mu * s / 2.0);
  const double rho = (r1n - r2n) / c;
  const double sigma = std::sqrt(std::max(0.0, 1.0 - rho * rho));
  const double x = sol.x;
  const double vr1 = gamma * ((lambda * y - x) - rho * (lambda * y + x)) / r1n;
  const double vr2 = -gamma * ((lambda * y - x) + rho * (lambda * y + x)) / r2n;
  const double vt1 = gamma * sigma * (y + lambda * x) / r1n;
  const double vt2 = gamma * sigma * (y + lambda * x) / r2n;
  sol.v1 = vr1 * i_r1 + vt1 * i_t1;
  sol.v2 = vr2 * i_r2 + vt2 * i_t2;
  return sol;
}

}  // namespace

namespace lambert_internal {
double TimeOfFlight(double x, double lambda) {
  return TimeOfFlightY(x, ComputeY(x, lambda), lambda);
}
}  // namespace lambert_internal

LambertSolution SolveLambert(const Vector3d& r1, const Vector3d& r2, double tof, double mu,
                             LambertWay way) {
  CheckInputs(r1, r2, tof, mu);
  const Vector3d h = r1.cross(r2);
  const double sin_abs = h.norm() / (r1.norm() * r2.norm());
  if (sin_abs < kLambertCollinearSin) {
    throw std::invalid_argument(fmt::format(
        "Lambert: r1 and r2 are (anti-)collinear (|sin dtheta| = {:.3g}): the transfer plane is "
        "undetermined; give a reference normal",
        sin_abs));
  }
  const double dtheta_short = std::atan2(h.norm(), r1.dot(r2));  // in (0, pi)
  if (way == LambertWay::kShort) return SolveInPlane(r1, r2, tof, mu, h.normalized(), dtheta_short);
  return SolveInPlane(r1, r2, tof, mu, -h.normalized(), 2.0 * kPi - dtheta_short);
}

LambertSolution SolveLambert(const Vector3d& r1, const Vector3d& r2, double tof, double mu,
                             const Vector3d& normal) {
  CheckInputs(r1, r2, tof, mu);
  if (!normal.allFinite() || normal.norm() == 0.0) {
    throw std::invalid_argument("Lambert: the reference normal must be finite and non-zero");
  }
  const Vector3d n = normal.normalized();
  const Vector3d h = r1.cross(r2);
  const double sin_abs = h.norm() / (r1.norm() * r2.norm());
  Vector3d i_h;
  if (sin_abs >= kLambertCollinearSin) {
    i_h = h.dot(n) >= 0.0 ? Vector3d(h.normalized()) : Vector3d(-h.normalized());
  } else {
    // Collinear: the plane containing r1 and the part of n perpendicular to r1.
    const Vector3d i_r1 = r1.normalized();
    const Vector3d n_perp = n - n.dot(i_r1) * i_r1;
    if (n_perp.norm() < kLambertCollinearSin) {
      throw std::invalid_argument(
          "Lambert: r1, r2 collinear and the reference normal parallel to them: no plane");
    }
    i_h = n_perp.normalized();
  }
  // Transfer angle counter-clockwise about i_h, in [0, 2 pi).
  double dtheta = std::atan2(i_h.dot(h), r1.dot(r2));
  if (dtheta < 0.0) dtheta += 2.0 * kPi;
  if (std::sin(0.5 * dtheta) * std::sqrt(r1.norm() * r2.norm()) == 0.0 ||
      (sin_abs < kLambertCollinearSin && r1.dot(r2) > 0.0)) {
    throw std::invalid_argument(
        "Lambert: r1 and r2 point the same way (transfer angle 0 or 360 deg): radial transfer, "
        "not handled");
  }
  return SolveInPlane(r1, r2, tof, mu, i_h, dtheta);
}

}  // namespace lincov::transition
