#pragma once
// Velocity-correction mechanization errors of seed 001 (McLean & Cicolani 1965), App. B.
//
// The commanded correction v_d (km/s, GCRS) is executed as v_a: the direction of v_a is tilted
// from v_d by a pointing angle eps ~ N(0, sigma_eps), the plane of v_d and v_a at an angle
// theta ~ U[0, pi) about v_d; the magnitude is |v_a| = |v_d| + N(0, sigma_c) (cut-off) +
// N(0, sigma_p |v_d|) (thrust level). The mechanization error is v_a - v_d.
//
// For v_d ~ N(0, C_d), C_d = G (W - P) G^T (App. C), its second-moment matrix is, to first order
// in eps (DESIGN.md "Mechanization error S"):
//   S = sigma_c^2 E[u u^T] + sigma_p^2 C_d + (sigma_eps^2 / 2) (tr(C_d) I - C_d),  u = v_d/|v_d|.
// The neglected terms are O(sigma_eps^4 |v_d|^2) and O(sigma_eps^2 sigma_c^2), about 1e-3 of S
// for the seed's values.
//
// Example (S feeds the correction event (C3)-(C5) together with S_M):
//   const Matrix3d S = MechanizationCovariance(G * (W - P) * G.transpose(), MechanizationErrors{});
#include <boost/random/normal_distribution.hpp>
#include <boost/random/uniform_real_distribution.hpp>
#include <cmath>

#include "models/constants.h"
#include "models/types.h"

namespace lincov::models {

/// Error model of the velocity-correction mechanization (App. B). All must be >= 0.
struct MechanizationErrors {
  /// Engine cut-off error, 1 sigma, km/s (seed: 0.1 m/s).
  double cutoff_sigma_kms{constants::kCutoffSigmaKms};
  /// Thrust-level error, 1 sigma, as a fraction of |v_d| (seed: 1 %).
  double proportional_sigma{constants::kProportionalSigma};
  /// Pointing error eps, 1 sigma, rad (seed: 1 deg).
  double pointing_sigma_rad{constants::kPointingSigmaRad};
};

/// E[u u^T], u = v/|v|, for v ~ N(0, C), 3x3 dimensionless, same frame as C (C in any units).
/// In the eigenbasis of C (eigenvalues lambda_k) it is diagonal with
///   E[u_i^2] = int_0^inf lambda_i (1 + 2 lambda_i t)^-1 prod_k (1 + 2 lambda_k t)^-1/2 dt,
/// evaluated by tanh-sinh quadrature (Boost.Math) after the change of variable
/// 1 + 2 t tr(C) = 1/x^2, which maps [0, inf) onto (0, 1] and leaves a bounded, smooth integrand
/// even for zero eigenvalues. Zero eigenvalues give E[u_i^2] = 0; C = 0 gives I/3 (direction
/// isotropic, the limit of c I as c -> 0); isotropic C gives I/3.
/// Eigenvalues in [-1e-12 max|lambda|, 16 eps max|lambda|] are round-off (below the eigen-solver's
/// resolution) and are set to zero; the change in E is below 6e-8.
/// Throws std::invalid_argument if C is not finite, not symmetric (to 1e-10 of its largest entry)
/// or has an eigenvalue below -1e-12 max|lambda|.
Matrix3d ExpectedDirectionOuterProduct(const Matrix3d& C);

/// Mechanization error covariance S, 3x3, km^2/s^2, GCRS (App. B, DESIGN.md formula above), for a
/// commanded correction v_d ~ N(0, C_d), C_d 3x3 km^2/s^2. Throws as
/// ExpectedDirectionOuterProduct, and std::invalid_argument on a negative error parameter.
Matrix3d MechanizationCovariance(const Matrix3d& C_d, const MechanizationErrors& errors);

/// Draws a unit vector uniformly distributed on the sphere (normalised N(0, I) draw).
template <typename Rng>
Vector3d UniformUnitVector(Rng& rng) {
  boost::random::normal_distribution<double> normal(0.0, 1.0);
  Vector3d u;
  do {
    u << normal(rng), normal(rng), normal(rng);
  } while (u.squaredNorm() == 0.0);
  return u.normalized();
}

/// Draws the correction actually made, v_a (km/s, frame of v_d), for a commanded v_d (km/s), per
/// App. B: eps ~ N(0, pointing_sigma), theta ~ U[0, pi), |v_a| = |v_d| + N(0, cutoff_sigma) +
/// N(0, proportional_sigma |v_d|). For v_d = 0 the direction is uniform on the sphere. A negative
/// drawn magnitude (possible when |v_d| is comparable to the cut-off error) reverses v_a, as the
/// Gaussian model implies.
///
/// Randomness: Rng is any UniformRandomBitGenerator; lincov uses std::mt19937_64, one engine per
/// Monte Carlo sample seeded from (seed, sample index), so that results do not depend on the
/// number of threads (DESIGN.md "Randomness"). Draws use boost::random's normal (ziggurat) and
/// uniform_real distributions, whose algorithms are fixed (unlike std::normal_distribution's,
/// which are implementation-defined), so a seed reproduces the same flights with any standard
/// library. The number of engine calls per draw is not fixed (the ziggurat may reject).
template <typename Rng>
Vector3d ExecutedCorrection(const Vector3d& v_d, const MechanizationErrors& errors, Rng& rng) {
  boost::random::normal_distribution<double> normal(0.0, 1.0);
  const double vd_norm = v_d.norm();
  if (vd_norm == 0.0) {
    const Vector3d u = UniformUnitVector(rng);
    return errors.cutoff_sigma_kms * normal(rng) * u;
  }
  const Vector3d u = v_d / vd_norm;
  const double eps = errors.pointing_sigma_rad * normal(rng);
  boost::random::uniform_real_distribution<double> uniform_theta(0.0, constants::kPi);
  const double theta = uniform_theta(rng);
  const Vector3d e1 = u.unitOrthogonal();
  const Vector3d e2 = u.cross(e1);
  const Vector3d n = std::cos(theta) * e1 + std::sin(theta) * e2;  // tilt direction, unit, _|_ u
  const Vector3d u_a = std::cos(eps) * u + std::sin(eps) * n;
  const double cutoff = errors.cutoff_sigma_kms * normal(rng);
  const double thrust = errors.proportional_sigma * vd_norm * normal(rng);
  return (vd_norm + cutoff + thrust) * u_a;
}

}  // namespace lincov::models
