#pragma once
// The geometry section of the default lunar-return report (issue 14 item 4): how the seed's
// headline findings depend on the reference geometry we chose (the seed gives none). At the
// config's landing latitude the entry range angle phi is varied over the range the return plane
// reaches in the TEI epoch window (the branch of the config's own reference), and at each phi the
// reference is re-targeted (reference.entry_range_angle_rad = phi: the targeting solves for the
// site's longitude and the TEI epoch) and cases 1a, 1b, 3a and 1c (those of the config) are run
// with both laws. Engine values and linearized landing values only (no App. D sampling):
//   - FLS/FTA ratio of the total RMS correction (Table II's last column) per case,
//   - FLS/FTA ratio of the first correction, case 1a,
//   - RMS vacuum-perigee altitude error, FTA and FLS, case 1b, linearized:
//     sqrt(J W J^T)_00 with J = EntryJacobian (lincov/entry_phase.h) at the final correction and
//     W the law's W just after it (the linear column of Table IV),
//   - the smallest angle to the anti-site axis over the corrections (lincov/conditioning.h).
// Points run in parallel over `threads`, each in its own result slot: the study does not depend
// on the thread count.
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "lincov/lunar_return/lunar_return.h"
#include "reports/figure.h"
#include "reports/table.h"

namespace lincov {

/// The cases the study runs when the config has them (issue 14 item 4).
inline const std::vector<std::string>& GeometryStudyCases() {
  static const std::vector<std::string> ids = {"1a", "1b", "3a", "1c"};
  return ids;
}

struct GeometryCase {
  std::string id;
  double fta_total_rms_mps{0.0};
  double fls_total_rms_mps{0.0};
  double fls_to_fta_total_ratio{0.0};
  double fls_to_fta_first_ratio{0.0};
  double fta_perigee_altitude_rms_km_linear{0.0};
  double fls_perigee_altitude_rms_km_linear{0.0};
};

struct GeometryPoint {
  double phi_rad{0.0};                ///< requested entry range angle
  double landing_longitude_deg{0.0};  ///< solved east longitude
  std::string tei_epoch_utc;          ///< TEI epoch found
  double min_anti_site_angle_deg{0.0};
  std::vector<GeometryCase> cases;  ///< in GeometryStudyCases() order, those of the config
  std::string error;                ///< why the point failed (targeting), or empty
};

/// The range of phi (rad) at which the return plane of the scenario's reference crosses its
/// site's latitude over the TEI epoch window, on the branch (northbound or southbound) of the
/// reference itself, intersected with the targeting's (0.05, 1.5) rad. From the reference
/// carried with the Moon (transition/return_geometry): the plane points at angle phi from the
/// entry u(phi) = cos(phi) u_e + sin(phi) n x u_e with K . u(phi) = sin(geocentric latitude).
struct PhiRange {
  double lo{0.0};
  double hi{0.0};
};
PhiRange ReachablePhiRange(const LunarReturnScenario& scenario);

struct GeometryStudy {
  double latitude_deg{0.0};
  PhiRange range;
  double reference_phi_rad{0.0};  ///< the scenario's own phi
  std::vector<GeometryPoint> points;
};

/// The study at config.report.geometry_points (default 10; issue 14: 8-12) values of phi, the
/// midpoints of equal parts of the
/// reachable range (the ends, where the epoch found reaches the window's edge, are avoided).
/// @throws Interrupted if cancel became true.
GeometryStudy RunGeometryStudy(const LunarReturnScenario& scenario, int threads,
                               const std::atomic<bool>* cancel = nullptr);

/// Table "geometry": one row per phi: longitude, TEI epoch, smallest anti-site angle, the ratios
/// and the perigee-altitude errors; a row with the seed's values (001 Table II, IV case 1b).
reports::Table GeometryTable(const GeometryStudy& study);

/// Figure "geometry_ratio": FLS/FTA total ratio vs phi per case, the seed's 0.52 (case 1a) as
/// a horizontal line, the scenario's phi marked. Figure "geometry_perigee": RMS perigee-altitude
/// error (linear) vs phi, FTA and FLS, case 1b, the seed's 1.50 / 2.11 km as lines.
std::vector<reports::Figure> GeometryFigures(const GeometryStudy& study);

}  // namespace lincov
