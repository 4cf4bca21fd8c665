#pragma once
// The circumlunar reference's geometry as the report shows it (issue 14): the conditioning of
// perigee guidance at points 4-6 and a study of procedure 3 against the perigee-to-site angle
// alpha0 over the range the return plane reaches at the site's latitude.
//
// Conditioning (seed 000 sec. 5): perigee guidance puts the return plane through the vehicle's
// position r0 and the site r_L; the seed measures the angle (r0, r_L) in the direction of motion
// (its alpha and eta branch on "< 180 deg" / "> 180 deg"). Near 180 deg the plane through the two
// directions is ill-determined: a change d of either direction across the plane tilts it by
// ~d / |sin(angle)|. The angle is flagged within kConditioningFlagDeg of 180 deg. The angle is
// taken to the site's direction at the reference landing time (the seed's r_L0, the
// PerigeeTarget's u_l0), from the reference's state at each point.
//
// Geometry study: alpha0 on an even grid over the reachable band (transition/return_geometry's
// ThrowUnreachable for the reference's Moon-carried return and the config's epoch window: the
// band of the crossing branch that holds the reference's alpha0), each geometry its own
// reference targeted with reference.perigee_to_site_angle_deg = alpha0 at the config's latitude;
// at each: the angles at points 4-6, procedure 3's linear RMS corrections 4-6, and a small
// Monte Carlo of procedure 3 (FlyCircumlunarSample, the run's seed) for the MC/linear ratio.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "lincov/circumlunar/circumlunar.h"
#include "lincov/circumlunar/circumlunar_monte_carlo.h"
#include "lincov/scenario/scenario.h"

namespace lincov {

/// The flag's half-width about 180 deg (the "within 20 deg of 180 deg").
inline constexpr double kConditioningFlagDeg = 20.0;

/// The sentence the report and results.json give for the flag.
const char* ConditioningFlagMeaning();

/// Angle r0 -> r_L0 (rad, in [0, 2 pi), in the direction of motion) at points 4, 5, 6 of the
/// reference.
std::array<double, 3> PerigeeGuidanceAngles(const CircumlunarScenario& s);

/// |angle - 180 deg| < kConditioningFlagDeg.
bool ConditioningFlagged(double angle_rad);

/// The reachable alpha0 bands (rad, lo < hi), one per crossing branch ("northbound",
/// "southbound"), of the reference's return at the config's latitude over its epoch window.
struct Alpha0Band {
  double lo_rad{0.0};
  double hi_rad{0.0};
  std::string branch;
};
std::vector<Alpha0Band> ReachableAlpha0Bands(const CircumlunarScenario& s);

/// The bands "between LO and HI rad (BRANCH)" that transition::UnreachableGeometry's message
/// names, in its order (the exception carries only their union as numbers).
std::vector<Alpha0Band> BandsFromMessage(const std::string& message);

/// One geometry of the study.
struct CircumlunarGeometryPoint {
  double alpha0_rad{0.0};
  bool ok{false};
  std::string failure;                  ///< why the geometry was not analysed (if !ok)
  double landing_longitude_deg{0.0};    ///< the solved site longitude
  std::string tli_utc;                  ///< the solved TLI epoch
  std::array<double, 3> angle_rad{};    ///< r0 -> r_L0 at points 4-6
  std::array<double, 3> linear_mph{};   ///< procedure 3's linear RMS corrections 4-6
  std::array<SampleStatistic, 3> mc{};  ///< procedure 3's Monte Carlo RMS corrections 4-6
  int mc_samples{0};
  int mc_failed{0};
};

struct CircumlunarGeometryStudy {
  Alpha0Band band;  ///< the band swept
  double latitude_deg{0.0};
  std::vector<CircumlunarGeometryPoint> points;  ///< in increasing alpha0
};

/// The study with `points` geometries (>= 2) and `mc_samples` Monte Carlo samples each (0: none;
/// else >= 2), geometries on context.threads workers (results do not depend on it).
/// @throws Interrupted (context.cancel), std::runtime_error if no band holds the reference.
CircumlunarGeometryStudy StudyCircumlunarGeometry(const CircumlunarScenario& s, int points,
                                                  int mc_samples, const RunContext& context);

}  // namespace lincov
