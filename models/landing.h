#pragma once
// The one landing model of lincov (DESIGN.md "One landing model"; seed 001 App. D):
// from the state at atmospheric entry (radius 6500 km) at time t_E,
//   t_F(phi) = (0.00933 phi + 0.00254) days        (eq. (2) used from entry, as (D4)-(D5))
//   cos phi  = u_E . u_L(t_E + t_F(phi))           ((D3)-(D5): the site moves with the Earth)
// solved by iteration, t_L = t_E + t_F, and the crossrange CR from tan CR = tan i sin phi with
// i the angle between the actual plane (r_E x v_E) and the desired plane (u_E x u_L).
#include "models/earth_rotation.h"
#include "models/types.h"

namespace lincov::models {

/// Entry-to-landing flight time, s, for an entry range angle phi (rad): seed 001 eq. (2).
double FlightTimeFromEntry(double phi_rad);
/// d t_F / d phi, s/rad (0.00933 day/rad): the only part of eq. (2) the linear theory uses.
double FlightTimeSlope();

struct LandingConditions {
  double entry_time{0.0};         ///< t_E, TDB s
  double entry_range_angle{0.0};  ///< phi, rad, in [0, pi]
  double flight_time{0.0};        ///< t_F, s
  double landing_time{0.0};       ///< t_L = t_E + t_F, TDB s
  double inclination{0.0};        ///< relative inclination i of actual to desired plane, rad
  /// Crossrange, km of arc on the Earth's surface (R_earth * CR); signed: positive when the site
  /// lies on the side of the actual plane its normal r_E x v_E points to.
  double crossrange_km{0.0};
  Vector3d site_unit_gcrs{Vector3d::Zero()};  ///< u_L at t_L
  int iterations{0};
};

/// Landing conditions from the entry state (km, km/s, GCRS) at t_E. Throws std::runtime_error if
/// the iteration does not converge (it is a contraction: |d phi/d phi| <= omega * 806 s ~ 0.06).
LandingConditions EvaluateLanding(double t_entry, const Vector6d& entry_state,
                                  const EarthRotation& earth, const LandingSite& site);

/// Azimuth from north (rad, clockwise towards east) of the track of a plane with unit normal n
/// (direction of motion n x u) at the point u on the sphere; the seed's alpha.
double TrackAzimuth(const Vector3d& n, const Vector3d& u, const Vector3d& pole);

}  // namespace lincov::models
