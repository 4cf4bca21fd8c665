#pragma once
// Conditioning of the fixed-landing-site (FLS) family at each velocity correction of the
// lunar-return reference (issue 14; DESIGN.md "The reference geometry is ours to choose").
//
// FLS guidance (seed 001 (3), App. A) accepts any return in the four-parameter family
// zeta = [phi, alpha, t_L, V_p] that lands on the site: psi = Phi(t, t_p) psi_p (A20), 6x4,
// partitioned as (A21) psi = [psi1 rho1; psi2 rho2] with psi1 (3x3) the position partials of
// phi, alpha and t_L. M = psi2 psi1^-1 needs psi1 well conditioned. Rotating the return plane
// about the site's direction u_L (the azimuth alpha) moves the vehicle by |u_L x r| per rad,
// which vanishes when the vehicle lies on the anti-site axis -u_L: then psi1 loses a direction,
// the azimuth freedom is gone and FLS behaves like FTA.
//
// Per correction we report the angle between the vehicle's reference position r(t) and -u_L
// (u_L = the site's unit vector, GCRS, at the reference landing time t_L: the
// reference's landing_site_unit_gcrs) and the singular values of psi1 with its t_L column
// expressed per radian of the Earth's rotation (x 1/omega_E), so that all three columns are km
// per radian of arc at the Earth: phi downrange, alpha about u_L, omega_E t_L under the site.
// A correction closer than kAntiSiteFlagDeg to -u_L is flagged.
#include <string>
#include <vector>

#include "lincov/lunar_return/lunar_return.h"

namespace lincov {

/// Flag threshold, deg: within 5 deg of -u_L the azimuth column of psi1 is below
/// sin(5 deg) = 9 % of the vehicle's distance per rad (issue 14).
inline constexpr double kAntiSiteFlagDeg = 5.0;

struct CorrectionConditioning {
  int number{0};                    ///< correction number, 1-based
  double t_h{0.0};                  ///< hours after TEI
  double anti_site_angle_deg{0.0};  ///< angle(r(t), -u_L), deg in [0, 180]
  /// Singular values of psi1 diag(1, 1, 1/omega_E), descending, km/rad.
  Vector3d psi1_singular_values_km_per_rad{Vector3d::Zero()};
  double psi1_condition_number{0.0};  ///< largest / smallest singular value
  bool flagged{false};                ///< anti_site_angle_deg < kAntiSiteFlagDeg
};

/// One row per correction of the scenario's schedule, in time order.
std::vector<CorrectionConditioning> ComputeConditioning(const LunarReturnScenario& scenario);

/// The report's sentence on what a flag means for the results (names the flagged corrections;
/// says that none is flagged otherwise).
std::string ConditioningNote(const std::vector<CorrectionConditioning>& rows);

}  // namespace lincov
