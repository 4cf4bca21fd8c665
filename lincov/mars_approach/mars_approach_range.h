#pragma once
// The midcourse range determination of the Mars approach (seed 003, eqs. (1)-(2), Figure 3):
// the vehicle-Earth range error from angles measured in the vehicle-Earth-Moon and
// vehicle-Earth-Sun triangles, days_from_earth after departure on the transfer's geocentric
// escape hyperbola (orientation source "transfer").
#include <vector>

#include "lincov/mars_approach/mars_approach_config.h"
#include "lincov/mars_approach/mars_approach_reference.h"

namespace lincov {

/// Eqs. (1)-(2), Figure 3.
struct RangeDetermination {
  double r_e_km{0.0};   ///< vehicle-Earth range at days_from_earth
  double r_em_km{0.0};  ///< Earth-Moon distance then
  double b_moon_deg{0.0}, a_moon_deg{0.0}, c_moon_deg{0.0};
  double sigma_b_moon_km{0.0}, sigma_c_moon_km{0.0};  ///< eq. (1), eq. (2) at the actual B
  double a_sun_deg{0.0}, b_sun_deg{0.0}, c_sun_deg{0.0};
  double sigma_b_sun_km{0.0}, sigma_c_sun_km{0.0};
  std::vector<double> curve_b_deg, curve_sigma_eq1_km, curve_sigma_eq2_km;  ///< Moon, vs B
};

/// Eqs. (1)-(2) and Figure 3, days_from_earth after departure on the transfer's geocentric
/// escape hyperbola (orientation source "transfer").
RangeDetermination MakeRangeDetermination(const MarsApproachConfig& config,
                                          const MarsApproachNominal& nominal);

}  // namespace lincov
