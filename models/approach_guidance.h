#pragma once
// Planetary approach guidance from one star-to-body angle (seed 003, Hamer & Johnson 1972):
// the pure geometry. States are [r; v] (6x1, km, km/s) relative to the target body (Mars) in an
// inertial frame; angles in rad; mu in km^3/s^2.
//
// Conventions (the seed leaves signs open):
//  - A deviation direction l (unit 3x1) is given by (theta_n, delta_n) about the NOMINAL state:
//    theta_n = angle at the vehicle between l and the line of sight to the body centre (-r_hat),
//    delta_n = angle between l and the nominal orbital plane (towards +h),
//      l = cos(theta_n) (-r_hat) + sin(theta_n) [cos(delta_n) t_hat + sin(delta_n) h_hat],
//    t_hat = h_hat x r_hat (in plane, perpendicular to r, in the direction of motion).
//  - D = l . (r_a - r_n)  (eq. (4); D > 0 when the actual vehicle is ahead along l).
//  - The star-to-body angle theta of a direction l at a position r is the angle between l and the
//    line of sight -r (the seed's theta, "angle between deviation vector and body center").
//    Then eq. (4) is, for l pointing at a star (fixed direction), the figure 5 relation
//      D = r_n cos(theta_n) - r_a cos(theta_a),
//    which for theta_n = 90 deg is D = -r_a cos(theta_a) ~ -r_n cos(theta_a): the seed's
//    "D ~ r_n cos(theta_a)" with theta measured from the opposite end of the line of sight.
//  - lambda: angle in the orbital plane from V to the guidance impulse,
//    u(lambda) = cos(lambda) v_hat + sin(lambda) (v_hat x h_hat); v_hat x h_hat points away from
//    the body's side of the velocity line (an impulse along u(90 deg) raises the periapsis).
//    With gamma the flight-path angle (from the local horizontal, < 0 approaching), u makes the
//    angle gamma + lambda with the horizontal, as in the seed's eq. (3).
#include "models/types.h"

namespace lincov::models {

// --- Deviation directions and D ---

/// Unit direction l (3x1, frame of x_nominal) of the deviation at (theta_n, delta_n) about the
/// nominal state (see file comment). @throws std::invalid_argument if r or h is zero.
Vector3d DeviationDirection(const Vector6d& x_nominal, double theta_n, double delta_n);

/// Eq. (4): D = l . (r_actual - r_nominal), km.
double DeviationFromPositions(const Vector3d& l, const Vector3d& r_actual,
                              const Vector3d& r_nominal);

/// Star-to-body angle theta (rad, [0, pi]) of the fixed direction l seen from position r (km):
/// the angle between l and the line of sight -r.
double StarToBodyAngle(const Vector3d& l, const Vector3d& r);

/// Figure 5 relation: D from the measured angle theta_a and range r_a and the nominal theta_n,
/// r_n: D = r_n cos(theta_n) - r_a cos(theta_a), km. Exact for l fixed in inertial space.
double DeviationFromAngle(double theta_a, double r_a, double theta_n, double r_n);

/// The substitute-star conversion of the text: theta_a = theta_m - dtheta, dtheta = theta_m_n -
/// theta_n (the difference of the nominal angles of the measurement star and of the desired
/// direction). Exact when the star, the desired direction and the actual line of sight lie in
/// one plane with the nominal line of sight.
double SubstituteStarAngle(double theta_m_measured, double theta_m_nominal, double theta_n);

/// The desired direction l rotated about r_nominal into the plane of r_nominal and the star
/// direction s (both 3x1, unit not required), keeping its angle to r_nominal ("the direction of
/// the desired star must be rotated about r_n into the plane of the measurement star"); the
/// result lies on the same side of r_nominal as s. @throws std::invalid_argument if s is parallel
/// to r_nominal.
Vector3d RotateIntoStarPlane(const Vector3d& r_nominal, const Vector3d& l, const Vector3d& s);

// --- Measurement error ---

/// Eq. (5): sigma_D = sqrt((cos(theta) sigma_r)^2 + (r sin(theta) sigma_theta)^2), km
/// (theta rad, r and sigma_r km, sigma_theta rad). Eq. (7) is its theta = 90 deg value.
double SigmaDeviation(double theta, double r, double sigma_r, double sigma_theta);

/// Range error of the subtended-angle method (seed 003 after its ref. 11):
/// sigma_r = sqrt(r^2/R^2 (sigma_R^2 + r^2 sigma_alpha^2)), km (r, R, sigma_R km; sigma_alpha
/// rad).
double SigmaRangeSubtended(double r, double body_radius, double sigma_radius, double sigma_alpha);

// --- The approach-guidance impulse, eq. (3) ---

/// Flight-path angle gamma = asin(r_hat . v_hat), rad (< 0 approaching).
double FlightPathAngle(const Vector6d& x);

/// Unit impulse direction u(lambda) (3x1) of the state x (see file comment).
Vector3d ImpulseDirection(const Vector6d& x, double lambda);

/// Both roots of eq. (3) and the lesser in magnitude, km/s (signed along u(lambda)).
struct ApproachDeltaV {
  double plus{0.0};    ///< the "+" root of eq. (3)
  double minus{0.0};   ///< the "-" root
  double lesser{0.0};  ///< the root of smaller magnitude (the seed's choice)
  bool real{false};    ///< false if the discriminant is negative (no impulse along u reaches
                       ///< r_p_target); the roots are then NaN
};

/// Eq. (3): the impulse along u(lambda) that makes the periapsis radius r_p_target (km) from a
/// state of radius r (km), speed v (km/s) and flight-path angle gamma (rad). Two-body.
ApproachDeltaV ApproachDeltaVEq3(double r, double v, double gamma, double lambda, double r_p_target,
                                 double mu);

/// Eq. (3) for the state x (6x1): r = |r|, V = |v|, gamma = FlightPathAngle(x).
ApproachDeltaV ApproachDeltaVEq3(const Vector6d& x, double lambda, double r_p_target, double mu);

// --- Plane orientation (appendix) ---

/// Inclination of the orbit plane of x to the frame's x-y plane, rad in [0, pi].
double Inclination(const Vector6d& x);
/// Longitude of the ascending node of the orbit plane of x, rad in (-pi, pi].
double NodeLongitude(const Vector6d& x);

/// Appendix: dLambda_N/di from Lambda_N = Lambda_inf - asin(tan(xi_inf) cot(i)), xi_inf the
/// latitude of V at the sphere of influence: tan(xi_inf) csc^2(i) (1 - tan^2(xi_inf)
/// cot^2(i))^(-1/2). Dimensionless. NOTE: the seed prints this without the factor tan(xi_inf),
/// which is not the derivative of its own Lambda_N formula (tests check against a central
/// difference of that formula).
double NodeShiftPerInclination(double inclination, double xi_inf);

struct PlaneChange {
  double dv{0.0};  ///< Delta V_pc = 2 V1 sin(phi/2), km/s
  /// The seed's beta = asin(sin(phi) / (2 sin(phi/2))) = 90 deg - phi/2, rad: the angle between
  /// Delta V_pc and V2 (the angle to V1 is its supplement, 90 deg + phi/2; asin cannot return
  /// that, so the seed's "angle between Delta V_pc and V" is read as the one to V2).
  double beta{0.0};
};
/// Appendix: the impulse that turns a velocity of magnitude v1 (km/s) by phi (rad) at constant
/// magnitude. beta -> 90 deg as phi -> 0.
PlaneChange PlaneChangeDeltaV(double v1, double phi);

// --- Midcourse range determination, eqs. (1)-(2) ---

/// Eq. (1): range error when A (at the vehicle) and B (at the Earth) are measured in the
/// vehicle-Earth-Moon (or -Sun) triangle: sigma_re^2 = (r_m / sin A sigma_A)^2 +
/// [r_em (cos B cot A - sin B) sigma_B]^2; r_m = vehicle-to-Moon range, r_em = Earth-Moon
/// distance (km); angles rad. Returns km.
double RangeSigmaMeasuringB(double a, double b, double r_m, double r_em, double sigma_a,
                            double sigma_b);

/// Eq. (2): range error when A and C (at the Moon) are measured: sigma_re^2 =
/// (r_e cot A sigma_A)^2 + (r_e cot C sigma_C)^2, km.
double RangeSigmaMeasuringC(double a, double c, double r_e, double sigma_a, double sigma_c);

/// The triangle vehicle-Earth-body from the Earth-vehicle range r_e, the Earth-body distance
/// r_eb (km) and the angle B at the Earth (rad): returns A (at the vehicle), C (at the body), rad,
/// and the vehicle-body range r_b, km.
struct RangeTriangle {
  double a{0.0};
  double c{0.0};
  double r_b{0.0};
};
RangeTriangle SolveRangeTriangle(double r_e, double r_eb, double b);

}  // namespace lincov::models
