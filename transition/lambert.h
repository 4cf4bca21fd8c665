#pragma once
// Lambert's problem, single revolution: the two-body conic through r1 and r2 (3x1, km, any
// inertial frame centred on the body of gravitational parameter mu, km^3/s^2) with time of
// flight tof (s). Algorithm: D. Izzo, "Revisiting Lambert's problem", Celestial Mechanics and
// Dynamical Astronomy 121 (2015) 1-15: the non-dimensional time-of-flight equation T(x) in
// Lancaster-Blanchard variables, the paper's initial guess (eqs. 30) and Householder (quartic)
// iterations on T(x) - T* with the analytic derivatives of its eqs. (22); Battin's hypergeometric
// series near the parabola (|x - 1| small). Zero revolutions only (M = 0 in the paper).
//
// Which way round. Two points do not say in which sense the vehicle moves. The caller says it:
//  - by LambertWay (short: transfer angle in (0, pi); long: in (pi, 2 pi)), the orbit plane
//    being the plane of r1 and r2; or
//  - by a reference normal n (e.g. the ecliptic pole for a prograde heliocentric transfer): the
//    vehicle moves counter-clockwise about n, the transfer angle is measured that way, and the
//    way (short or long) follows from it.
//
// The 180 degree degeneracy. When r1 and r2 are (anti-)collinear the transfer plane is not
// determined by them: any plane containing r1 carries a solution, with the same radial and
// transverse speeds (Izzo's lambda = sqrt(r1 r2) cos(dtheta/2) / s passes smoothly through 0, so
// the in-plane solution has no singularity at 180 deg). Near 180 deg the plane, and hence the
// direction of v1 and v2, becomes infinitely sensitive to the positions: a physical property of
// the problem, not a numerical one. Here:
//  - lambda is computed from cos(dtheta/2) (no cancellation in 1 - c/s);
//  - with LambertWay, a transfer angle within kLambertCollinearSin (|sin dtheta| r1 r2 below
//    that fraction of r1 r2) of 0 or 180 deg throws std::invalid_argument: the plane is
//    undetermined; supply a normal instead;
//  - with a reference normal, the plane near collinearity is the one containing r1 and the
//    component of n perpendicular to r1 (exactly 180 deg is then well defined).
//
// Example:
//   const LambertSolution s = SolveLambert(r_earth, r_mars, tof, constants::kGmSun,
//                                          Vector3d::UnitZ());  // prograde about +z
//   // PropagateKepler([r1; s.v1], tof, mu) reproduces [r2; s.v2]
#include "models/types.h"

namespace lincov::transition {

enum class LambertWay {
  kShort,  ///< transfer angle in (0, pi)
  kLong,   ///< transfer angle in (pi, 2 pi)
};

struct LambertSolution {
  Vector3d v1;                 ///< velocity at r1 on the transfer, 3x1, km/s, frame of r1
  Vector3d v2;                 ///< velocity at r2, 3x1, km/s
  double transfer_angle{0.0};  ///< rad, in (0, 2 pi), in the sense of motion
  double x{0.0};               ///< Izzo's converged variable x (x < 1 ellipse, > 1 hyperbola)
  int iterations{0};           ///< Householder iterations used
};

/// Below this |sin(transfer angle)| the positions are treated as collinear (see file comment):
/// 1e-10 rad of angle is 0.015 km at 1 AU, far below any ephemeris accuracy.
inline constexpr double kLambertCollinearSin = 1e-10;

/// Single-revolution Lambert solution in the plane of r1 and r2 (see file comment).
/// r1, r2: 3x1, km; tof: s, > 0; mu: km^3/s^2, > 0.
/// @throws std::invalid_argument for non-positive tof or mu, zero or non-finite positions, or
/// (anti-)collinear r1, r2 (|sin dtheta| < kLambertCollinearSin): use the normal overload.
/// @throws std::runtime_error if the iteration does not converge (names the inputs).
LambertSolution SolveLambert(const Vector3d& r1, const Vector3d& r2, double tof, double mu,
                             LambertWay way);

/// As above, the sense of motion being counter-clockwise about `normal` (3x1, any length > 0).
/// Robust through 0 and 180 deg transfer angles (the plane then contains r1 and normal's
/// component perpendicular to r1). @throws std::invalid_argument also if normal is parallel to r1
/// at a collinear geometry, or is zero.
LambertSolution SolveLambert(const Vector3d& r1, const Vector3d& r2, double tof, double mu,
                             const Vector3d& normal);

namespace lambert_internal {
/// Izzo's non-dimensional time of flight T(x) for lambda in [-1, 1], zero revolutions
/// (eqs. 18 and 20 of the paper; Battin's series for |x^2 - 1| < 0.4).
double TimeOfFlight(double x, double lambda);
}  // namespace lambert_internal

}  // namespace lincov::transition
