#include "models/kepler.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "models/constants.h"

namespace lincov::models {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 2.0 * constants::kPi;

/// Iteration cap of the universal-anomaly solves: bracket expansion by doubling (< 64 steps
/// cover the double range from a sensible guess) plus bisection (53 halvings reach eps) with
/// margin; Newton normally converges in < 10, Laguerre-Conway in 2-4.
constexpr int kMaxUniversalIterations = 300;
/// Convergence of the universal-anomaly solve: step or bracket below this many eps of |chi|, or
/// residual below this many eps of the largest term of the Kepler equation (rounding level).
constexpr double kUniversalTolEps = 4.0;
/// |alpha r0| below which the conic is treated as parabolic for the initial guess only.
constexpr double kParabolicGuessBand = 1e-6;
/// Order n of the Laguerre-Conway iteration: Conway (1986) found n = 5 fastest and the choice
/// uncritical (any n >= 2 converges for the Kepler equation).
constexpr double kLaguerreOrder = 5.0;
/// Newton iterations on Kepler's equation E - e sin E = M for the elliptic initial guess, and the
/// step (rad) below which they stop: the guess then carries ~1e-9 of relative error, which one
/// Laguerre step of the universal equation (order >= 3) removes.
constexpr int kGuessKeplerIterations = 8;
constexpr double kGuessKeplerTolRad = 1e-9;

/// |e - 1| below which PropagateLagrange refuses (the oracle is not meant for it).
constexpr double kLagrangeParabolicBand = 1e-6;
/// Danby's starting value E = M + 0.85 e sign(M) for Kepler's equation (Danby 1987, Celest.
/// Mech. 40, 303), converging for every e < 1.
constexpr double kDanbyGuess = 0.85;
/// Relative radius tolerance within which TimeToRadius says "at r_target now".
constexpr double kAtRadiusRelTol = 1e-12;

std::string DescribeState(double dt, const Vector3d& r0, const Vector3d& v0) {
  std::ostringstream os;
  os.precision(17);
  os << "dt = " << dt << " s, r0 = [" << r0.transpose() << "] km, v0 = [" << v0.transpose()
     << "] km/s";
  return os.str();
}

void CheckState(const char* where, double dt, const Vector3d& r0, const Vector3d& v0, double mu) {
  if (!(mu > 0.0) || !std::isfinite(mu) || !std::isfinite(dt) || !r0.allFinite() ||
      !v0.allFinite() || r0.norm() == 0.0) {
    std::ostringstream os;
    os.precision(17);
    os << where << ": invalid input (need mu > 0, r0 != 0, all finite): mu = " << mu << ", "
       << DescribeState(dt, r0, v0);
    throw std::invalid_argument(os.str());
  }
}

/// The elliptic initial guess chi = sqrt(a) (E1 - E0): E0 from e cos E0 = 1 - alpha r0,
/// e sin E0 = sigma0 sqrt(alpha) (sigma0 = r0.v0 / sqrt(mu)), E1 from Kepler's equation
/// E1 - e sin E1 = E0 - e sin E0 + n dt by Newton from Danby's start (revolutions kept).
double EllipticGuess(double r0, double sigma0, double alpha, double dt, double mu) {
  const double e_cos = 1.0 - alpha * r0;
  const double e_sin = sigma0 * std::sqrt(alpha);
  const double e = std::hypot(e_cos, e_sin);
  const double e0 = std::atan2(e_sin, e_cos);
  const double m = e0 - e_sin + std::sqrt(mu * alpha) * alpha * dt;
  const double revs = std::round(m / kTwoPi);
  const double m_red = m - revs * kTwoPi;  // in [-pi, pi]
  double ecc_anom = m_red + std::copysign(kDanbyGuess * e, m_red);
  for (int k = 0; k < kGuessKeplerIterations; ++k) {
    const double step =
        (ecc_anom - e * std::sin(ecc_anom) - m_red) / (1.0 - e * std::cos(ecc_anom));
    ecc_anom -= step;
    if (!(std::abs(step) > kGuessKeplerTolRad)) break;  // also stops on NaN
  }
  return (ecc_anom + revs * kTwoPi - e0) / std::sqrt(alpha);
}

/// Initial guesses for the universal anomaly: for an ellipse EllipticGuess (elliptic = true) or
/// Vallado (4th ed.) Algorithm 8's sqrt(mu) dt alpha, for a hyperbola Algorithm 8, sqrt(mu) dt / r0
/// near a parabola; any value of the right sign works because the solve is bracketed.
double InitialGuess(double r0, double rdotv, double alpha, double dt, double mu, bool elliptic) {
  const double sqrt_mu = std::sqrt(mu);
  const double fallback = sqrt_mu * dt / r0;
  double chi = fallback;
  if (alpha * r0 > kParabolicGuessBand) {
    chi = elliptic ? EllipticGuess(r0, rdotv / sqrt_mu, alpha, dt, mu) : sqrt_mu * dt * alpha;
  } else if (alpha * r0 < -kParabolicGuessBand) {
    const double a = 1.0 / alpha;
    const double sign = dt > 0.0 ? 1.0 : -1.0;
    chi =
        sign * std::sqrt(-a) *
        std::log(-2.0 * mu * alpha * dt / (rdotv + sign * std::sqrt(-mu * a) * (1.0 - r0 * alpha)));
  }
  if (!std::isfinite(chi) || chi == 0.0 || (chi > 0.0) != (dt > 0.0)) chi = fallback;
  return chi;
}

}  // namespace

namespace kepler_internal {

double SolveUniversalAnomaly(const Vector3d& r0_km, const Vector3d& v0_kms, double dt, double mu) {
  CheckState("SolveUniversalAnomaly", dt, r0_km, v0_kms, mu);
  if (dt == 0.0) return 0.0;
  const double sqrt_mu = std::sqrt(mu);
  const double r0 = r0_km.norm();
  const double sigma0 = r0_km.dot(v0_kms) / sqrt_mu;
  const double alpha = 2.0 / r0 - v0_kms.squaredNorm() / mu;
  const double target = sqrt_mu * dt;

  // F(chi) = sqrt(mu) t(chi) - sqrt(mu) dt is increasing (F' = r > 0) with F(0) < 0 for dt > 0,
  // > 0 for dt < 0. Overflow (cosh of a huge argument) means |chi| is far too large: it is given
  // the sign of chi so that it shrinks the bracket from the correct side. *noise is the sum of
  // the magnitudes of the terms of F, so that eps * noise is the rounding level of F.
  auto eval = [&](double chi, double* f, double* df, double* noise) {
    double sqrt_mu_t = 0.0, r = 0.0, c2 = 0.0, c3 = 0.0;
    UniversalKepler(chi, r0, sigma0, alpha, &sqrt_mu_t, &r, &c2, &c3);  // c2, c3 at alpha chi^2
    *f = sqrt_mu_t - target;
    *df = r;
    if (!std::isfinite(*f)) *f = chi > 0.0 ? kInf : -kInf;
    *noise = std::abs(sigma0) * chi * chi * c2 +
             std::abs((1.0 - alpha * r0) * chi * chi * chi) * c3 + r0 * std::abs(chi) +
             std::abs(target);
  };

  double lo = 0.0, hi = 0.0;  // F(lo) < 0 < F(hi)
  double chi = InitialGuess(r0, r0_km.dot(v0_kms), alpha, dt, mu, false);
  double f = 0.0, df = 0.0, noise = 0.0;
  // Expand from the guess away from zero until the root is bracketed.
  int iter = 0;
  for (; iter < kMaxUniversalIterations; ++iter) {
    eval(chi, &f, &df, &noise);
    if (f == 0.0) return chi;
    if (dt > 0.0) {
      if (f > 0.0) {
        hi = chi;
        break;
      }
      lo = chi;
    } else {
      if (f < 0.0) {
        lo = chi;
        break;
      }
      hi = chi;
    }
    chi *= 2.0;
  }
  // Newton inside the bracket, bisection when Newton leaves it or the function overflowed.
  for (; iter < kMaxUniversalIterations; ++iter) {
    double next = 0.5 * (lo + hi);
    if (std::isfinite(f) && df > 0.0) {
      const double newton = chi - f / df;
      if (newton > lo && newton < hi) next = newton;
    }
    const double step = std::abs(next - chi);
    chi = next;
    eval(chi, &f, &df, &noise);
    if (f == 0.0) return chi;
    if (f < 0.0) {
      lo = chi;
    } else {
      hi = chi;
    }
    const double tol = kUniversalTolEps * kEps * std::abs(chi);
    if (step <= tol || (hi - lo) <= tol || std::abs(f) <= kUniversalTolEps * kEps * noise) {
      return chi;
    }
  }
  throw std::runtime_error("SolveUniversalAnomaly: no convergence in " +
                           std::to_string(kMaxUniversalIterations) + " iterations for " +
                           DescribeState(dt, r0_km, v0_kms));
}

double SolveUniversalAnomalyLaguerre(const Vector3d& r0_km, const Vector3d& v0_kms, double dt,
                                     double mu) {
  CheckState("SolveUniversalAnomalyLaguerre", dt, r0_km, v0_kms, mu);
  if (dt == 0.0) return 0.0;
  const double sqrt_mu = std::sqrt(mu);
  const double r0 = r0_km.norm();
  const double sigma0 = r0_km.dot(v0_kms) / sqrt_mu;
  const double alpha = 2.0 / r0 - v0_kms.squaredNorm() / mu;
  const double target = sqrt_mu * dt;

  // F(chi) = sqrt(mu) t(chi) - sqrt(mu) dt is increasing (F' = r > 0) with F(0) < 0 for dt > 0,
  // > 0 for dt < 0. Overflow (cosh of a huge argument) means |chi| is far too large: it is given
  // the sign of chi so that it shrinks the bracket from the correct side. *noise is the sum of
  // the magnitudes of the terms of F, so that eps * noise is the rounding level of F.
  // F'' = dr/dchi = sigma0 (1 - psi c2) + (1 - alpha r0) chi (1 - psi c3) (Vallado eq. 2-113).
  auto eval = [&](double chi, double* f, double* df, double* d2f, double* noise) {
    double sqrt_mu_t = 0.0, r = 0.0, c2 = 0.0, c3 = 0.0;
    UniversalKepler<double, true>(chi, r0, sigma0, alpha, &sqrt_mu_t, &r, &c2, &c3);
    *f = sqrt_mu_t - target;
    *df = r;
    const double psi = alpha * chi * chi;
    *d2f = sigma0 * (1.0 - psi * c2) + (1.0 - alpha * r0) * chi * (1.0 - psi * c3);
    if (!std::isfinite(*f)) *f = chi > 0.0 ? kInf : -kInf;
    *noise = std::abs(sigma0) * chi * chi * c2 +
             std::abs((1.0 - alpha * r0) * chi * chi * chi) * c3 + r0 * std::abs(chi) +
             std::abs(target);
  };

  // The root lies in (lo, hi), F(lo) < 0 < F(hi); chi = 0 is one bound, the other is unknown
  // (infinite) until an iterate passes the root.
  double lo = dt > 0.0 ? 0.0 : -kInf;
  double hi = dt > 0.0 ? kInf : 0.0;
  double chi = InitialGuess(r0, r0_km.dot(v0_kms), alpha, dt, mu, true);
  double step = kInf;
  for (int iter = 0; iter < kMaxUniversalIterations; ++iter) {
    double f = 0.0, df = 0.0, d2f = 0.0, noise = 0.0;
    eval(chi, &f, &df, &d2f, &noise);
    if (f == 0.0) return chi;
    if (f < 0.0) {
      lo = chi;
    } else {
      hi = chi;
    }
    const double tol = kUniversalTolEps * kEps * std::abs(chi);
    if (step <= tol || (hi - lo) <= tol || std::abs(f) <= kUniversalTolEps * kEps * noise) {
      return chi;
    }
    // Laguerre-Conway step; bisection if it leaves the bracket, doubling while one side is open.
    double next = std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (lo + hi) : 2.0 * chi;
    if (std::isfinite(f) && std::isfinite(df) && std::isfinite(d2f) && df > 0.0) {
      const double n = kLaguerreOrder;
      const double disc =
          std::sqrt(std::abs((n - 1.0) * (n - 1.0) * df * df - n * (n - 1.0) * f * d2f));
      const double laguerre = chi - n * f / (df + disc);
      if (laguerre > lo && laguerre < hi) next = laguerre;
    }
    step = std::abs(next - chi);
    chi = next;
  }
  throw std::runtime_error("SolveUniversalAnomalyLaguerre: no convergence in " +
                           std::to_string(kMaxUniversalIterations) + " iterations for " +
                           DescribeState(dt, r0_km, v0_kms));
}

}  // namespace kepler_internal

Vector6d PropagateKepler(const Vector6d& x0, double dt, double mu, UniversalSolver solver) {
  return PropagateKepler<double>(x0, dt, mu, solver);
}

Matrix6d KeplerStm(const Vector6d& x0, double dt, double mu) {
  using Jet = ceres::Jet<double, 6>;
  Eigen::Matrix<Jet, 6, 1> x0_jet;
  for (int i = 0; i < 6; ++i) x0_jet(i) = Jet(x0(i), i);
  const Eigen::Matrix<Jet, 6, 1> x_jet = PropagateKepler<Jet>(x0_jet, Jet(dt), mu);
  Matrix6d phi;
  for (int i = 0; i < 6; ++i) phi.row(i) = x_jet(i).v.transpose();
  return phi;
}

Vector6d PropagateLagrange(const Vector6d& x0, double dt, double mu) {
  const Vector3d r0_vec = x0.head<3>();
  const Vector3d v0_vec = x0.tail<3>();
  CheckState("PropagateLagrange", dt, r0_vec, v0_vec, mu);
  const double r0 = r0_vec.norm();
  const double rdotv = r0_vec.dot(v0_vec);
  const double a = 1.0 / (2.0 / r0 - v0_vec.squaredNorm() / mu);  // km, < 0 hyperbola
  // e cos E0 = 1 - r0/a, e sin E0 = r0.v0 / sqrt(mu a) (ellipse); e cosh H0 = 1 - r0/a,
  // e sinh H0 = r0.v0 / sqrt(-mu a) (hyperbola). Bate, Mueller & White, ch. 4.
  const double e_cos = 1.0 - r0 / a;
  const int digits = std::numeric_limits<double>::digits - 2;
  double f = 0.0, g = 0.0, f_dot = 0.0, g_dot = 0.0;
  Vector3d r_vec;
  if (a > 0.0) {
    const double e_sin = rdotv / std::sqrt(mu * a);
    const double e = std::hypot(e_cos, e_sin);
    if (e > 1.0 - kLagrangeParabolicBand) {
      throw std::invalid_argument("PropagateLagrange: near-parabolic ellipse, e = " +
                                  std::to_string(e));
    }
    const double e0 = std::atan2(e_sin, e_cos);
    const double n = std::sqrt(mu / (a * a * a));
    const double m = e0 - e_sin + n * dt;
    const double revs = std::round(m / kTwoPi);
    const double m_red = m - revs * kTwoPi;  // in [-pi, pi]
    // E - M = e sin E lies in [-e, e]: a guaranteed bracket.
    std::uintmax_t max_iter = 100;
    const double e_red = boost::math::tools::newton_raphson_iterate(
        [&](double ecc_anom) {
          return std::make_pair(ecc_anom - e * std::sin(ecc_anom) - m_red,
                                1.0 - e * std::cos(ecc_anom));
        },
        m_red + std::copysign(kDanbyGuess * e, m_red), m_red - e, m_red + e, digits, max_iter);
    if (max_iter >= 100) throw std::runtime_error("PropagateLagrange: Kepler solve failed");
    const double de = e_red + revs * kTwoPi - e0;
    const double one_minus_cos = 2.0 * std::pow(std::sin(de / 2.0), 2);
    f = 1.0 - a / r0 * one_minus_cos;
    g = dt - (de - std::sin(de)) / n;
    r_vec = f * r0_vec + g * v0_vec;
    const double r = r_vec.norm();
    f_dot = -std::sqrt(mu * a) / (r * r0) * std::sin(de);
    g_dot = 1.0 - a / r * one_minus_cos;
  } else {
    const double e_sinh = rdotv / std::sqrt(-mu * a);
    const double e = std::sqrt(e_cos * e_cos - e_sinh * e_sinh);
    if (!(e > 1.0 + kLagrangeParabolicBand)) {
      throw std::invalid_argument("PropagateLagrange: near-parabolic hyperbola, e = " +
                                  std::to_string(e));
    }
    const double h0 = std::asinh(e_sinh / e);
    const double n = std::sqrt(mu / (-a * a * a));
    const double m = e_sinh - h0 + n * dt;
    // For M > 0: (e - 1) sinh H <= e sinh H - H = M <= e sinh H, so
    // asinh(M/e) <= H <= asinh(M/(e-1)); odd in M.
    const double lo = std::asinh(m / (m >= 0.0 ? e : e - 1.0));
    const double hi = std::asinh(m / (m >= 0.0 ? e - 1.0 : e));
    std::uintmax_t max_iter = 200;
    const double h_anom = m == 0.0
                              ? 0.0
                              : boost::math::tools::newton_raphson_iterate(
                                    [&](double hyp_anom) {
                                      return std::make_pair(e * std::sinh(hyp_anom) - hyp_anom - m,
                                                            e * std::cosh(hyp_anom) - 1.0);
                                    },
                                    0.5 * (lo + hi), lo, hi, digits, max_iter);
    if (max_iter >= 200) throw std::runtime_error("PropagateLagrange: Kepler solve failed");
    const double dh = h_anom - h0;
    const double one_minus_cosh = -2.0 * std::pow(std::sinh(dh / 2.0), 2);
    f = 1.0 - a / r0 * one_minus_cosh;
    g = dt - (std::sinh(dh) - dh) / n;
    r_vec = f * r0_vec + g * v0_vec;
    const double r = r_vec.norm();
    f_dot = -std::sqrt(-mu * a) / (r * r0) * std::sinh(dh);
    g_dot = 1.0 - a / r * one_minus_cosh;
  }
  Vector6d x;
  x << r_vec, f_dot * r0_vec + g_dot * v0_vec;
  return x;
}

OsculatingConic OsculatingConic::FromState(const Vector6d& x, double mu) {
  const Vector3d r_vec = x.head<3>();
  const Vector3d v_vec = x.tail<3>();
  CheckState("OsculatingConic::FromState", 0.0, r_vec, v_vec, mu);
  const double r = r_vec.norm();
  OsculatingConic c;
  c.h = r_vec.cross(v_vec);
  c.energy = 0.5 * v_vec.squaredNorm() - mu / r;
  c.a = -mu / (2.0 * c.energy);
  c.e_vec = ((v_vec.squaredNorm() - mu / r) * r_vec - r_vec.dot(v_vec) * v_vec) / mu;
  c.e = c.e_vec.norm();
  c.p = c.h.squaredNorm() / mu;
  c.rp = c.p / (1.0 + c.e);
  c.ra = c.e < 1.0 ? c.p / (1.0 - c.e) : kInf;
  return c;
}

double PerigeeRadius(const Vector6d& x, double mu) { return OsculatingConic::FromState(x, mu).rp; }

namespace {

/// Inverse semi-major axis (1 - e^2) / p, 1/km: from p and e rather than the energy, so that it is
/// consistent with them and exact zero for a parabola.
double InverseSemiMajorAxis(const OsculatingConic& c) { return (1.0 - c.e) * (1.0 + c.e) / c.p; }

double Period(const OsculatingConic& c, double mu) {
  const double a = 1.0 / InverseSemiMajorAxis(c);
  return kTwoPi * std::sqrt(a * a * a / mu);
}

/// atan(sqrt(q)) / sqrt(q) for q > 0, atanh(sqrt(-q)) / sqrt(-q) for q < 0, 1 at q = 0; both
/// forms are accurate to a few eps for any small |q| (no cancellation), so no series is needed.
double HalfAngleRatio(double q) {
  if (q == 0.0) return 1.0;
  const double s = std::sqrt(std::abs(q));
  return q > 0.0 ? std::atan(s) / s : std::atanh(s) / s;
}

/// Time from periapsis, s, to the point of universal anomaly chi (sqrt(km)) measured from
/// periapsis: sqrt(mu) t = e chi^3 c3(alpha chi^2) + rp chi (the universal Kepler equation with
/// r.v = 0 at the start and 1 - alpha rp = e). Both terms have the sign of chi: no cancellation
/// near e = 1, unlike E - e sin E.
double TimeFromPeriapsis(const OsculatingConic& c, double chi, double mu) {
  double c2 = 0.0, c3 = 0.0;
  kepler_internal::Stumpff(InverseSemiMajorAxis(c) * chi * chi, &c2, &c3);
  return (c.e * chi * chi * chi * c3 + c.rp * chi) / std::sqrt(mu);
}

/// Time from periapsis, s, of a point with half-angle parameter D = sqrt(p) tan(nu/2) (km^0.5),
/// when q = (1 - e)/(1 + e) D^2 / p = tan^2(E/2) or -tanh^2(H/2) is in [-kMaxHalfAngleQ,
/// kMaxHalfAngleQ]: chi = sqrt(a) E = 2 D / (1 + e) * atan(sqrt q) / sqrt q (ellipse) and the
/// hyperbolic analogue; chi = D for the parabola (then this is Barker's equation).
double TimeFromHalfAngle(const OsculatingConic& c, double d, double q, double mu) {
  return TimeFromPeriapsis(c, 2.0 * d / (1.0 + c.e) * HalfAngleRatio(q), mu);
}

/// Largest |q| = tan^2(E/2) (tanh^2(H/2)) for which the half-angle route is used: beyond it
/// |E| > 2 atan(1/2) = 0.93 rad (|H| > 1.1), where the classical E - e sin E (e sinh H - H) has no
/// cancellation, and the half-angle one would meet apoapsis (q -> inf) or the asymptote (q -> -1).
constexpr double kMaxHalfAngleQ = 0.25;

/// Time since periapsis, s, of a point at radius r (km) with r.v = rdotv (km^2/s) on conic c,
/// signed, < 0 before periapsis (for an ellipse: the nearest periapsis, result in [-P/2, P/2], so
/// that a state just before periapsis does not lose its digits in P - t).
double TimeSincePeriapsis(const OsculatingConic& c, double r, double rdotv, double mu) {
  // tan(nu/2) = sqrt(p/mu) r.v / (p - r (1 - e)) from e cos nu = p/r - 1, e sin nu =
  // sqrt(p/mu) r.v / r; the denominator is > 0 except at (or, by rounding, past) apoapsis.
  const double den = c.p - r * (1.0 - c.e);
  if (den > 0.0) {
    const double d = c.p * rdotv / (std::sqrt(mu) * den);
    const double q = (1.0 - c.e) / (1.0 + c.e) * d * d / c.p;
    if (std::abs(q) <= kMaxHalfAngleQ) return TimeFromHalfAngle(c, d, q, mu);
  }
  const double alpha = InverseSemiMajorAxis(c);
  if (c.e < 1.0) {
    // e cos E = 1 - r/a, e sin E = r.v / sqrt(mu a); E in [-pi, pi].
    const double a = 1.0 / alpha;
    const double ecc_anom = std::atan2(rdotv / std::sqrt(mu * a), 1.0 - r / a);
    return (ecc_anom - c.e * std::sin(ecc_anom)) / std::sqrt(mu * alpha * alpha * alpha);
  }
  // e sinh H = r.v / sqrt(-mu a).
  const double hyp_anom = std::asinh(rdotv * std::sqrt(-alpha / mu) / c.e);
  return (c.e * std::sinh(hyp_anom) - hyp_anom) / std::sqrt(-mu * alpha * alpha * alpha);
}

/// Time since periapsis, s (>= 0), of the outbound point at radius r_target (km) on conic c,
/// r_target within [rp, ra].
double OutboundTimeSincePeriapsis(const OsculatingConic& c, double r_target, double mu) {
  // D^2 = p tan^2(nu/2) = p (1 + e)(r - rp) / (p - r (1 - e)).
  const double den = c.p - r_target * (1.0 - c.e);
  const double above_rp = std::max(0.0, r_target - c.rp);
  if (den > 0.0) {
    const double q = (1.0 - c.e) * above_rp / den;
    if (std::abs(q) <= kMaxHalfAngleQ) {
      return TimeFromHalfAngle(c, std::sqrt(c.p * (1.0 + c.e) * above_rp / den), q, mu);
    }
  }
  const double alpha = InverseSemiMajorAxis(c);
  if (c.e < 1.0) {
    const double cos_e = std::clamp((1.0 - r_target * alpha) / c.e, -1.0, 1.0);
    const double ecc_anom = std::acos(cos_e);
    return (ecc_anom - c.e * std::sin(ecc_anom)) / std::sqrt(mu * alpha * alpha * alpha);
  }
  const double hyp_anom = std::acosh(std::max(1.0, (1.0 - r_target * alpha) / c.e));
  return (c.e * std::sinh(hyp_anom) - hyp_anom) / std::sqrt(-mu * alpha * alpha * alpha);
}

}  // namespace

double TimeToPeriapsis(const Vector6d& x, double mu) {
  const OsculatingConic c = OsculatingConic::FromState(x, mu);
  const double t_since =
      TimeSincePeriapsis(c, x.head<3>().norm(), x.head<3>().dot(x.tail<3>()), mu);
  if (c.e >= 1.0 || t_since <= 0.0) return -t_since;
  return Period(c, mu) - t_since;  // past periapsis: the next one
}

std::optional<double> TimeToRadius(const Vector6d& x, double r_target, double mu) {
  if (!(r_target > 0.0) || !std::isfinite(r_target)) {
    throw std::invalid_argument("TimeToRadius: r_target must be > 0 and finite, got " +
                                std::to_string(r_target));
  }
  const OsculatingConic c = OsculatingConic::FromState(x, mu);
  const double r = x.head<3>().norm();
  if (std::abs(r - r_target) <= kAtRadiusRelTol * r_target) return 0.0;
  if (r_target < c.rp) return std::nullopt;
  if (c.e < 1.0 && r_target > c.ra) return std::nullopt;

  const double t_now = TimeSincePeriapsis(c, r, x.head<3>().dot(x.tail<3>()), mu);
  const double t_out = OutboundTimeSincePeriapsis(c, r_target, mu);
  // Times from the nearest periapsis: inbound crossing at -t_out, outbound at +t_out, and for an
  // ellipse (t_now <= P/2 <= P - t_out) the next inbound one at P - t_out.
  if (t_now <= -t_out) return -t_out - t_now;
  if (t_now <= t_out) return t_out - t_now;
  if (c.e < 1.0) return Period(c, mu) - t_out - t_now;
  return std::nullopt;
}

}  // namespace lincov::models
