#pragma once
// The nonlinear midcourse guidance laws of seed 000 (Levine 1963, SGA Memo #52), each a function
//   dv = g(t, x_hat)     (3x1, km/s, GCRS axes)
// of the present time t (TDB s) and position/velocity estimate x_hat = [r; v] (6x1, km, km/s,
// GCRS), built from the memo's steps: step 1 ("integrate the present estimates") by the full
// dynamics the caller supplies (GuidanceDynamics), the conic steps by the two-body formulas.
//
//  - Position guidance (sec. 3): target = a position at a time; conic velocities by Lambert.
//  - Perilune guidance (sec. 4): target = perilune radius r_p and a fixed inertial plane eta;
//    steps 1-4 with the insensitive direction d.
//  - Perigee guidance (sec. 5): target = perigee radius and an Earth-fixed landing site; time of
//    arrival at perigee (1b), the iterative site rotation A with the "/16" (2a), plane eta, then
//    perilune steps 2-4 about the Earth.
//  - Improved perigee guidance (sec. 7): 1b with the empirical Delta t_p = k r_o (r_p - r'_p),
//    and the r_p3 construction of Figure 2 (r'_L, eta').
//
// Notes on the printed formulas (seed 000 as extracted):
//  - Step 2: "u_eta x u_r0" is the UNIT vector along eta x u_r0 (only then is r_p of length r_p:
//    |u|^2 = (1 + beta cos theta) + beta^2 (1 - (eta.u_r0)^2) = 1).
//  - Central angles theta are measured in the sense of motion and may exceed 180 deg (perigee
//    guidance from the Moon's sphere of influence): sin theta carries its sign, and step 2 puts
//    the rotated vector on the side of eta x u_r0 that sign says.
//  - Step 1's "y" is the velocity v; (e + cos phi)/(1 + e) r + r'_p r sin phi / sqrt(mu p) v is
//    the pericentre vector of the osculating conic of (r, v) (phi < 0 before pericentre).
//  - Sec. 7, 2b: "u(r x r'_p)" is the unit normal of the obtained orbit; we take it from r x v
//    (r x r'_p vanishes when step 1 integrates exactly to pericentre, as ours does).
#include <functional>
#include <optional>

#include "models/ephemeris.h"
#include "models/types.h"

namespace lincov::models {

/// A state (6x1, km, km/s, GCRS) at a time (TDB s).
struct TimedState {
  double t{0.0};
  Vector6d x{Vector6d::Zero()};
};

/// What the laws need from the outside world (models/ does not depend on transition/).
struct GuidanceDynamics {
  /// Full-dynamics propagation of a geocentric state (km, km/s, GCRS) from t0 to t1 (TDB s).
  std::function<Vector6d(double t0, const Vector6d& x0, double t1)> propagate;
  /// First sign change of g(t, x) along the full dynamics from (t0, x0) before t_max: its time
  /// and the state there (the laws' step 1 needs both; one integration gives them).
  std::function<std::optional<TimedState>(double t0, const Vector6d& x0, double t_max,
                                          const std::function<double(double, const Vector6d&)>& g)>
      find_event;
  /// Geocentric Moon state (GCRS) at t.
  std::function<BodyState(double t)> moon;
  /// Lambert: departure velocity (3x1, km/s) of the single-revolution conic from r1 to r2 (km)
  /// in time tof (s) about mu, moving counter-clockwise about `normal`.
  std::function<Vector3d(const Vector3d& r1, const Vector3d& r2, double tof, double mu,
                         const Vector3d& normal)>
      lambert_v1;
};

/// The central body of a conic step.
enum class CentralBody { kEarth, kMoon };

// ---------------------------------------------------------------------------------------------
// Conic steps of sec. 4 (pure two-body formulas; vectors in any inertial frame centred on the
// body of mu).

/// Step 1: pericentre vector r'_p (3x1, km) of the osculating conic of x = [r; v] (6x1).
Vector3d PericentreVector(const Vector6d& x, double mu);

/// Central angle from u_r0 to u in the sense of motion about the normal n: (cos, sin) with sin
/// signed ((u_r0 x u).n).
struct CentralAngle {
  double cos_theta{1.0};
  double sin_theta{0.0};
};
CentralAngle CentralAngleAbout(const Vector3d& r0, const Vector3d& r, const Vector3d& n);

/// Step 2: the vector of length r_p in the plane of unit normal eta at central angle theta from
/// u_r0 (cos theta given; the sign of sin theta picks the side, see the file comment).
Vector3d RotateIntoPlane(const Vector3d& r0, const CentralAngle& theta, const Vector3d& eta,
                         double r_p);

/// Step 3: velocity at r0 of the conic through r0 having its pericentre at r_p_vec. The conic lies
/// in the plane of r0 and r_p_vec; n (any vector with a positive component along the motion's
/// normal, e.g. eta) only says the sense: theta in (pi, 2 pi) when (r0 x r_p).n < 0. 3x1, km/s.
Vector3d PericentreConicVelocity(const Vector3d& r0, const Vector3d& r_p_vec, const Vector3d& n,
                                 double mu);

/// Step 4a: the insensitive direction d at r0 (unit, 3x1) for the conic with pericentre r_p_vec
/// (a velocity change along d does not change the pericentre radius to first order); n as in
/// PericentreConicVelocity, the memo's n being the transfer plane's normal.
Vector3d InsensitiveDirection(const Vector3d& r0, const Vector3d& r_p_vec, const Vector3d& n,
                              double mu);

/// Steps 3-4: dv = (v_c - v'_c) less its component along u_d, for desired pericentre r_p_vec
/// (plane normal n) and obtained pericentre r_p_obtained_vec (normal n_obtained).
Vector3d ConicCorrection(const Vector3d& r0, const Vector3d& r_p_vec, const Vector3d& n,
                         const Vector3d& r_p_obtained_vec, const Vector3d& n_obtained, double mu);

// ---------------------------------------------------------------------------------------------
// The laws.

/// Sec. 3: dv (km/s) that puts the estimate at r_target (km, centred on `body`, at t_target) at
/// t_target: integrate x_hat to t_target (full dynamics), Lambert from r0 to the obtained and to
/// the desired position (about `body`, sense of the present motion), difference.
Vector3d PositionGuidance(double t, const Vector6d& x_hat, double t_target,
                          const Vector3d& r_target_body, CentralBody body,
                          const GuidanceDynamics& dyn);

/// Sec. 4: perilune radius r_p (km) in the fixed plane of unit normal eta (selenocentric).
Vector3d PeriluneGuidance(double t, const Vector6d& x_hat, double r_p, const Vector3d& eta,
                          const GuidanceDynamics& dyn);

enum class PerigeeVariant {
  kOriginal,      ///< sec. 5
  kAdjustedTime,  ///< sec. 5 with the sec. 7 arrival-time term (procedure 2)
  kImproved,      ///< sec. 7: arrival-time term and the r_p3 construction (procedures 3, 4)
};

/// The targets of perigee guidance, from the nominal trajectory.
struct PerigeeTarget {
  double r_p{0.0};                   ///< desired perigee radius, km
  double t_p0{0.0};                  ///< nominal perigee time, TDB s
  Vector3d u_l0{Vector3d::UnitX()};  ///< unit r_L0: site at the nominal landing time, GCRS
  double alpha0{0.0};                ///< nominal angle perigee -> r_L0 in the sense of motion, rad
  Vector3d pole{Vector3d::UnitZ()};  ///< Earth's rotation axis, GCRS unit
  /// Earth rotation rate of the seed's A = (pi/12)(T_p - T_p0): pi/12 rad per hour, in rad/s.
  double earth_rate{0.0};
  /// Ratio of the re-entry angular speed to the Earth's (the seed's 16).
  double reentry_speed_ratio{16.0};
  /// Sec. 7's empirical Delta t_p = k r_o (r_p - r'_p), k in s/km^2 (see the config).
  double time_coefficient{0.0};
};

/// Diagnostics of one perigee-guidance evaluation.
struct PerigeeGuidanceDetail {
  double t_p{0.0};    ///< estimated perigee time, TDB s (1b)
  double A{0.0};      ///< site rotation, rad (2a)
  double alpha{0.0};  ///< angle perigee -> r_L, rad
  int iterations{0};
  Vector3d eta{Vector3d::Zero()};
  double r_p_obtained{0.0};  ///< km
};

/// Secs. 5 and 7. @throws std::runtime_error if no perigee is found within 5 days.
Vector3d PerigeeGuidance(double t, const Vector6d& x_hat, const PerigeeTarget& target,
                         PerigeeVariant variant, const GuidanceDynamics& dyn,
                         PerigeeGuidanceDetail* detail = nullptr);

}  // namespace lincov::models
