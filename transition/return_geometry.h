#pragma once
// The epoch search of both references (transition/lunar_return_reference, transition/
// circumlunar_reference) over a window of up to a lunar month, and the reachability of a
// requested arrival geometry.
//
// Carried return: the entry geometry (unit entry position u_e, unit plane normal n, GCRS) of one
// targeted return is expressed in the Moon's frame (e1 = Earth->Moon, e3 = the Moon's orbital
// pole, e2 = e3 x e1) at a Moon-relative event (TEI for the lunar return, perilune for the
// circumlunar flight) and carried to other epochs rigidly in that frame, with the entry time
// shifted by the epoch offset. Over hours this is the rigid plane of transition/site_crossing;
// over a month it follows the Moon (13 deg/day), which the rigid plane cannot. It is a guess:
// the Moon's distance and speed change over the month, so the targeting re-solves the trajectory
// at the epoch found and repeats the scan there.
//
// Geometry roots (epoch offsets, h):
//   site given:     n . u_L(t_E + t_F(phi)) = 0 with phi = angle(u_e -> u_L) (fixed point), phi
//                   in (0.05, 1.5) rad (transition/site_crossing's rule and score);
//   latitude + phi: the point u(phi) = cos(phi) u_e + sin(phi) n x u_e has the site's geocentric
//                   latitude D_L: asin(K . u(phi)) = D_L (K the Earth's pole); the site's
//                   longitude then follows from the Earth's rotation at t_L = t_E + t_F(phi).
#include <optional>
#include <stdexcept>
#include <string>

#include "models/earth_rotation.h"
#include "models/ephemeris.h"
#include "models/types.h"

namespace lincov::transition {

/// The requested arrival geometry is met at no epoch of the search window: bad input
/// (std::invalid_argument, exit status 2 upstream). what() is one line that names the reachable
/// band for the window and what to change.
class UnreachableGeometry : public std::invalid_argument {
 public:
  UnreachableGeometry(const std::string& message, double reachable_latitude_deg,
                      double angle_min_rad, double angle_max_rad)
      : std::invalid_argument(message),
        reachable_latitude_deg_(reachable_latitude_deg),
        angle_min_rad_(angle_min_rad),
        angle_max_rad_(angle_max_rad) {}
  /// Geodetic latitudes within +- this (deg) lie under the return plane at some epoch.
  double reachable_latitude_deg() const { return reachable_latitude_deg_; }
  /// Smallest and largest value of the requested angle (phi, or alpha0 for the circumlunar
  /// flight) at which the return plane crosses the site's latitude within the window, rad, over
  /// both crossings (northbound and southbound; what() gives each one's range); NaN when the
  /// latitude is outside the band.
  double angle_min_rad() const { return angle_min_rad_; }
  double angle_max_rad() const { return angle_max_rad_; }

 private:
  double reachable_latitude_deg_;
  double angle_min_rad_;
  double angle_max_rad_;
};

/// One return's entry geometry in the Moon's frame (see the file comment).
struct CarriedReturn {
  double frame_time{0.0};     ///< TDB s of the Moon-relative event of the source trajectory
  double entry_time{0.0};     ///< t_E of the source trajectory, TDB s
  double base_offset_h{0.0};  ///< epoch offset (from the guess) of the source trajectory, h
  Vector3d u_e_moon{Vector3d::UnitX()};  ///< unit entry position, Moon frame
  Vector3d n_moon{Vector3d::UnitZ()};    ///< unit normal r_E x v_E, Moon frame
};

/// Entry geometry at an epoch offset (from the guess).
struct CarriedEntry {
  double entry_time{0.0};  ///< TDB s
  Vector3d u_e{Vector3d::UnitX()};
  Vector3d n{Vector3d::UnitZ()};
};

/// The carried return of the trajectory with entry state x_e (GCRS) at t_e, Moon-relative event at
/// frame_time, computed at epoch offset base_offset_h.
CarriedReturn CarryReturn(const models::EphemerisTable& ephemeris, double frame_time, double t_e,
                          const Vector6d& x_e, double base_offset_h);
/// Its entry geometry at epoch offset offset_h (same origin as base_offset_h).
CarriedEntry CarriedAt(const CarriedReturn& carried, const models::EphemerisTable& ephemeris,
                       double offset_h);

/// The epoch search window and the names its messages use.
struct EpochWindow {
  double guess_tdb{0.0};  ///< the epoch guess, TDB s
  double half_width_h{24.0};
  std::string event;  ///< "TEI" or "TLI"
};

/// Site given: the crossing of the site with phi in (0.05, 1.5) rad in offsets [-w, w] (0.05 h
/// steps) minimising |phi - phi_guess| + 0.01/h |offset - prefer_offset_h|; nullopt if none.
struct CarriedCrossing {
  double epoch_offset_h{0.0};
  double phi_rad{0.0};
};
std::optional<CarriedCrossing> ScanCarriedSiteCrossing(
    const CarriedReturn& carried, const models::EphemerisTable& ephemeris,
    const models::EarthRotation& earth, const models::LandingSite& site, const EpochWindow& window,
    double phi_guess_rad, double prefer_offset_h);

/// Latitude + phi: the root offset of asin(K . u(phi)) = geocentric_latitude in [-w, w] nearest
/// prefer_offset_h; nullopt if none.
std::optional<double> ScanLatitudeCrossing(const CarriedReturn& carried,
                                           const models::EphemerisTable& ephemeris,
                                           const Vector3d& pole, double geocentric_latitude_rad,
                                           double phi_rad, const EpochWindow& window,
                                           double prefer_offset_h);

/// East longitude (rad, in (-pi, pi]) of the point at angle phi from the entry along the plane of
/// `entry` at t_L = t_E + t_F(phi): the longitude that puts a site of that latitude there.
double LongitudeAtRange(const CarriedEntry& entry, const models::EarthRotation& earth,
                        double phi_rad);

/// Throws UnreachableGeometry for the site's geodetic latitude over the window: the latitude band
/// (largest plane inclination over the scanned epochs) if the latitude is outside it, else the
/// range of the angle at which the plane crosses the latitude. The angle is phi (angle_name
/// "entry range angle phi") or phi - angle_shift_rad (alpha0 = phi - the entry -> perigee angle);
/// requested_angle_rad is the requested value, or nullopt when the site is given (then the
/// range is compared with (0.05, 1.5) rad of phi).
[[noreturn]] void ThrowUnreachable(const CarriedReturn& carried,
                                   const models::EphemerisTable& ephemeris, const Vector3d& pole,
                                   const models::LandingSite& site, const EpochWindow& window,
                                   const std::string& angle_name,
                                   std::optional<double> requested_angle_rad,
                                   double angle_shift_rad);

}  // namespace lincov::transition
