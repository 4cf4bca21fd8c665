#pragma once
// The arrival-parameter map of seed 001 App. A: from the arrival parameters
//   zeta = [phi (rad), alpha (rad), t_L (s, TDB), V_p (km/s)]     (R_p and D_L held fixed)
// to the position and velocity at the time of *reference* perigee t_p, x(t_p) (6x1, km, km/s,
// GCRS), through (A2)-(A8) with DESIGN.md's corrections:
//   u_L(t_L)  the site at landing (the Earth rotates about the pole K at omega);
//   c = north cos alpha + east sin alpha, the direction of motion at the site (azimuth from
//       north, towards east; the plane normal is n = u_L x c);
//   the conic of (R_p, V_p): entry at radius 6500 km is nu_E before perigee and dt_Ep earlier
//       (from the conic, not the seed's fixed 12 deg / 122 s: "One landing model");
//   phi_p = phi - nu_E, u_p = u_L cos phi_p - c sin phi_p, u_v = u_L sin phi_p + c cos phi_p
//       (so the vehicle moves toward the site: u_v . c > 0 at phi_p = 0);
//   t_a = t_L - t_F(phi) + dt_Ep, the perturbed trajectory's perigee time;
//   x(t_p) = [R_p u_p - V_p u_v (t_a - t_p);  V_p u_v - A_p (t_a - t_p)]     (A8)
// with A_p = -mu R_p u_p / R_p^3 the perigee acceleration (the seed's second "V_p" in (A8)).
// psi_p = dx(t_p)/dzeta (6x4, (A9)) is taken by ceres::Jet automatic differentiation.
#include <ceres/jet.h>

#include <cmath>

#include "models/constants.h"
#include "models/types.h"

namespace lincov::models {

/// Fixed quantities of the map (everything but zeta).
struct ArrivalGeometry {
  Vector3d site_unit_ref{Vector3d::UnitX()};     ///< u_L at the reference landing time, GCRS
  double landing_time_ref{0.0};                  ///< reference t_L, TDB s
  Vector3d pole{Vector3d::UnitZ()};              ///< Earth's rotation axis K, GCRS
  double omega{constants::kEarthRotationRate};   ///< rad/s
  double perigee_radius{0.0};                    ///< R_p, km (constrained)
  double entry_radius{constants::kEntryRadius};  ///< km
  double perigee_time_ref{0.0};                  ///< t_p of the reference, TDB s
  double mu{constants::kGmEarth};
};

/// Angle nu_E (rad) and time dt_Ep (s) from entry radius r_E inbound to perigee on the conic of
/// perigee radius rp and perigee speed vp (ellipse or hyperbola).
template <typename T>
void EntryToPerigee(const T& rp, const T& vp, double r_entry, double mu, T* nu, T* dt) {
  using std::acos;
  using std::acosh;
  using std::atan2;
  using std::cos;
  using std::log;
  using std::sin;
  using std::sinh;
  using std::sqrt;
  const T p = rp * rp * vp * vp / mu;
  const T e = p / rp - 1.0;
  const T cos_nu = (p / r_entry - 1.0) / e;
  *nu = acos(cos_nu);
  const T a = rp / (1.0 - e);  // < 0 for a hyperbola
  if (e < 1.0) {
    // Eccentric anomaly: tan(E/2) = sqrt((1-e)/(1+e)) tan(nu/2); M = E - e sin E.
    const T big_e = 2.0 * atan2(sqrt(1.0 - e) * sin(*nu / 2.0), sqrt(1.0 + e) * cos(*nu / 2.0));
    *dt = sqrt(a * a * a / mu) * (big_e - e * sin(big_e));
  } else {
    // Hyperbolic anomaly: tanh(H/2) = sqrt((e-1)/(e+1)) tan(nu/2); M = e sinh H - H.
    const T x = sqrt((e - 1.0) / (e + 1.0)) * sin(*nu / 2.0) / cos(*nu / 2.0);
    const T big_h = log((1.0 + x) / (1.0 - x));  // 2 atanh(x)
    *dt = sqrt(-a * a * a / mu) * (e * sinh(big_h) - big_h);
  }
}

/// x(t_p) (6x1, km, km/s, GCRS) for arrival parameters zeta = [phi, alpha, t_L, V_p].
template <typename T>
Eigen::Matrix<T, 6, 1> ArrivalMap(const Eigen::Matrix<T, 4, 1>& zeta, const ArrivalGeometry& g) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  using V3 = Eigen::Matrix<T, 3, 1>;
  const T& phi = zeta(0);
  const T& alpha = zeta(1);
  const T& t_l = zeta(2);
  const T& vp = zeta(3);
  // Site at t_L: rotate the reference site about K by omega (t_L - t_L,ref) (Rodrigues).
  const T angle = g.omega * (t_l - g.landing_time_ref);
  const V3 k = g.pole.cast<T>();
  const V3 u0 = g.site_unit_ref.cast<T>();
  const V3 u_l = u0 * cos(angle) + k.cross(u0) * sin(angle) + k * (k.dot(u0)) * (1.0 - cos(angle));
  const V3 east_raw = k.cross(u_l);
  const V3 east = east_raw / sqrt(east_raw.squaredNorm());
  const V3 north = u_l.cross(east);
  const V3 c = north * cos(alpha) + east * sin(alpha);
  T nu_e, dt_ep;
  EntryToPerigee(T(g.perigee_radius), vp, g.entry_radius, g.mu, &nu_e, &dt_ep);
  const T phi_p = phi - nu_e;
  const V3 u_p = u_l * cos(phi_p) - c * sin(phi_p);
  const V3 u_v = u_l * sin(phi_p) + c * cos(phi_p);
  const T flight =
      (constants::kFlightTimeSlopeDaysPerRad * phi + constants::kFlightTimeOffsetDays) *
      constants::kSecondsPerDay;
  const T t_a = t_l - flight + dt_ep;
  const T dt = t_a - g.perigee_time_ref;
  const V3 r_p = u_p * g.perigee_radius;
  const V3 v_p = u_v * vp;
  const V3 a_p = -g.mu / (g.perigee_radius * g.perigee_radius * g.perigee_radius) * r_p;
  Eigen::Matrix<T, 6, 1> x;
  x.template head<3>() = r_p - v_p * dt;
  x.template tail<3>() = v_p - a_p * dt;
  return x;
}

/// psi_p = dx(t_p)/dzeta, 6x4 (seed 001 (A9)), columns phi [km/rad, km/s/rad], alpha [same],
/// t_L [km/s, km/s^2], V_p [s, 1], by ceres::Jet.
Matrix64d ArrivalJacobian(const Vector4d& zeta, const ArrivalGeometry& g);

}  // namespace lincov::models
