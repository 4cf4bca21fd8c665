#pragma once
// The epoch scan that both references (transition/lunar_return_reference, transition/
// circumlunar_reference) use to put the landing site in the return plane: with the return
// trajectory carried rigidly in epoch, scan epoch offsets for the Earth-fixed site crossing the
// entry plane at an entry range angle phi consistent with the one landing model,
//   phi = angle in the plane from u_e to u_L(t_E + offset + t_F(phi))   (fixed-point iteration),
// keep sign changes of n . u_L with phi in (0.05, 1.5) rad (entry ranges an Apollo-type vehicle
// flies) and continuous between the two scan points, interpolate the root linearly, and prefer
// phi near the guess and small offsets.
#include <optional>

#include "models/earth_rotation.h"
#include "models/types.h"

namespace lincov::transition {

/// In-plane angle from u_e to u_l measured in the direction of motion (unit normal n), rad in
/// (-pi, pi].
double SignedPlaneAngle(const Vector3d& u_e, const Vector3d& u_l, const Vector3d& n);

struct SiteCrossing {
  double epoch_offset_h{0.0};  ///< the new epoch offset unknown: current + the root, h
  double phi_rad{0.0};         ///< the entry range angle there
};

/// Scans offsets in [-window_h, window_h] (0.05 h steps) from the entry at entry_time (TDB s)
/// with unit entry position u_e and unit plane normal n (GCRS); current_offset_h is the epoch
/// unknown the trajectory was computed with. nullopt if no crossing qualifies.
std::optional<SiteCrossing> ScanSiteCrossing(const models::EarthRotation& earth,
                                             const models::LandingSite& site, double entry_time,
                                             const Vector3d& u_e, const Vector3d& n,
                                             double window_h, double phi_guess_rad,
                                             double current_offset_h);

}  // namespace lincov::transition
