#pragma once
// A lunar-return reference from given states (a user's trajectory, e.g. read from a CCSDS OEM by
// lincov/lunar_return/oem_reference) instead of our targeting (transition/lunar_return_reference):
// the same LunarReturnReference object the engine consumes, built from the interpolated states.
//   TEI      the first state (t_0, x_0);
//   entry    the first inbound crossing |r| = R_entry of the interpolated states (FindEntry);
//   perigee  our dynamics from the entry state to r . v = 0 (as the targeted reference);
//   site     the landing model (models/landing) on the entry plane: the point u(phi) = cos(phi)
//            u_E + sin(phi) n x u_E (n = unit(r_E x v_E)) at the site's geocentric latitude D_L,
//            a cos(phi) + b sin(phi) = sin(D_L) with a = K . u_E, b = K . (n x u_E) (K the
//            Earth's pole), the root in (0, pi) nearest the guess; t_L = t_E + t_F(phi) and the
//            longitude from the Earth's rotation at t_L (transition/return_geometry's
//            LongitudeAtRange). The targeted reference satisfies the same equations (its site is
//            in the plane at phi), so the two agree for the same trajectory.
// Drift: our dynamics from (t_0, x_0) against the given states, |r_ours(t) - r_given(t)| (km) at
// entry and its largest value over the samples up to entry: how far the force model of our STMs
// is from the one that made the trajectory.
#include <optional>
#include <stdexcept>
#include <string>

#include "transition/lunar_return_reference.h"
#include "transition/state_interpolation.h"

namespace lincov::transition {

// FindEntry and kEntryRadiusToleranceKm: transition/state_interpolation.h.

struct ReferenceDrift {
  double at_entry_km{0.0};            ///< |r_ours(t_E) - r_given(t_E)|
  double max_km{0.0};                 ///< largest |r_ours - r_given| over the samples and t_E
  double velocity_at_entry_kms{0.0};  ///< |v_ours(t_E) - v_given(t_E)|
};

/// The landing site's latitude is not met on the entry plane (|sin D_L| > the plane's reach) or
/// only at phi outside (0, pi): bad input, names both.
class SiteNotOnTrack : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct ImportedLunarReturn {
  LunarReturnReference reference;
  ReferenceDrift drift;
};

/// The reference from `states` (GCRS, TDB s) with entry at t_entry (FindEntry), our `dynamics`
/// (perigee, drift, Earth rotation), the site's geodetic latitude and the phi guess (rad).
/// The solver fields of the result are zero and ceres_report says "imported".
/// @throws SiteNotOnTrack, std::runtime_error (no vacuum perigee within 1 h of entry).
ImportedLunarReturn ImportLunarReturn(const StateInterpolator& states, double t_entry,
                                      const LunarReturnDynamics& dynamics,
                                      double site_geodetic_latitude_rad, double phi_guess_rad);

}  // namespace lincov::transition
