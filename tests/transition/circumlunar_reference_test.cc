#include "transition/circumlunar_reference.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "models/constants.h"
#include "models/kepler.h"
#include "models/time_scales.h"

namespace lincov::transition {
namespace {

namespace c = lincov::constants;

CircumlunarSpec LevineSpec() {
  CircumlunarSpec spec;
  // Apollo 8's TLI, 1968-12-21 15:41 UTC (configs/levine1963.yaml).
  spec.tli_epoch_guess_tdb = models::UtcIsoToTdbSeconds("1968-12-21T15:41:00");
  spec.parking_radius_km = c::kRadiusEarth + 185.0;
  spec.perilune_radius_km = c::kRadiusMoon + 150.0;
  spec.perigee_radius_km = c::kRadiusEarth + 38.0;
  spec.site = models::LandingSite::FromGeodetic(13.3 * c::kDegToRad, -169.15 * c::kDegToRad);
  return spec;
}

TEST(CircumlunarReference, LaplaceSphereOfInfluence) {
  // Oracle: Laplace's r = D (m_Moon / m_Earth)^(2/5) with the mass ratio 0.0123000371 (IAU 2009
  // best estimate, independent of the GM constants the code uses): 66,182.9 km at the mean
  // distance 384,400 km. The code's GM ratio 4902.800066 / 398600.4418 = 0.0123000367 differs by
  // 3.3e-8 (1.3e-8 in r), so 1e-7 relative catches any other formula: the m_M / (m_E + m_M)
  // variant is 0.49 % smaller, an exponent 2/5 in integer arithmetic (0) gives D.
  constexpr double kMoonEarthMassRatio = 0.0123000371;
  const double expected = 384400.0 * std::pow(kMoonEarthMassRatio, 0.4);
  EXPECT_NEAR(LaplaceSphereOfInfluence(384400.0), expected, 1e-7 * expected);
  // The textbook check (Bate, Mueller & White Table 7.1: ~66,000 km with their masses).
  EXPECT_NEAR(expected, 66200.0, 662.0);
}

TEST(CircumlunarReference, TargetsFreeReturn) {
  const CircumlunarSpec spec = LevineSpec();
  PropagatorOptions options;
  const CircumlunarDynamics dyn = MakeCircumlunarDynamics(spec, options);
  const auto start = std::chrono::steady_clock::now();
  const CircumlunarReference ref = TargetCircumlunar(spec, dyn);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("targeting %.1f s: %s\n", seconds, ref.ceres_report.c_str());
  std::printf("TLI %s speed %.6f km/s theta %.4f rad\n",
              models::TdbSecondsToIso(ref.tli_time).c_str(), ref.tli_speed, ref.tli_position_angle);
  std::printf("perilune alt %.4f km at TLI+%.3f h; SOI %.1f km (D %.1f) in %.3f h out %.3f h\n",
              ref.perilune_altitude_km, (ref.perilune_time - ref.tli_time) / 3600.0,
              ref.soi_radius_km, ref.earth_moon_distance_km,
              (ref.soi_entry_time - ref.tli_time) / 3600.0,
              (ref.soi_exit_time - ref.tli_time) / 3600.0);
  std::printf("entry TLI+%.3f h phi %.4f perigee %.4f km at TLI+%.3f h, landing +%.3f h\n",
              (ref.entry_time - ref.tli_time) / 3600.0, ref.entry_range_angle,
              ref.perigee_radius_km, (ref.perigee_time - ref.tli_time) / 3600.0,
              (ref.landing_time - ref.tli_time) / 3600.0);
  // Residuals: the convergence criterion (cost < 1e-8 km^2 -> each |r| < 1.5e-4 km).
  for (double r : ref.final_residual_km) EXPECT_LT(std::abs(r), 1.5e-4);
  // Independent checks of what the residuals encode. Perilune altitude from the event state
  // (not the h-residual): 1e-3 km, the residual bound times the conic's dr/dh factor (~2).
  EXPECT_NEAR(ref.perilune_altitude_km, 150.0, 1e-3);
  // The integrated vacuum perigee differs from the osculating conic at entry by the Moon's and
  // Sun's pull over ~130 s: below 0.05 km.
  EXPECT_NEAR(ref.perigee_radius_km, spec.perigee_radius_km, 0.05);
  // Retrograde flyby (the figure-eight family).
  const Vector3d pole = dyn.ephemeris->State(models::Body::kMoon, ref.tli_time)
                            .r.cross(dyn.ephemeris->State(models::Body::kMoon, ref.tli_time).v);
  EXPECT_LT(ref.flyby_normal_mci.dot(pole), 0.0);
  // About six days (issue 8): 5 to 7 days TLI -> landing.
  const double days = (ref.landing_time - ref.tli_time) / c::kSecondsPerDay;
  EXPECT_GT(days, 5.0);
  EXPECT_LT(days, 7.0);
  // SOI crossings at the Laplace radius, in order.
  EXPECT_LT(ref.soi_entry_time, ref.perilune_time);
  EXPECT_GT(ref.soi_exit_time, ref.perilune_time);
  EXPECT_NEAR((ref.tli_state.head<3>()).norm(), spec.parking_radius_km, 1e-9);
  // TLI burn tangential: r . v = 0 to rounding.
  EXPECT_NEAR(ref.tli_state.head<3>().dot(ref.tli_state.tail<3>()), 0.0, 1e-8);
}

TEST(CircumlunarReference, SiteGivenRoundTripsThroughAlpha0) {
  const CircumlunarSpec spec = LevineSpec();
  const CircumlunarDynamics dyn = MakeCircumlunarDynamics(spec, PropagatorOptions{});
  const CircumlunarReference site = TargetCircumlunar(spec, dyn);

  CircumlunarSpec given = LevineSpec();
  given.site = models::LandingSite::FromGeodetic(13.3 * c::kDegToRad, 0.0);  // longitude unknown
  given.perigee_to_site_angle_rad = site.perigee_to_site_angle_rad;
  const CircumlunarDynamics dyn2 = MakeCircumlunarDynamics(given, PropagatorOptions{});
  const auto start = std::chrono::steady_clock::now();
  const CircumlunarReference ref = TargetCircumlunar(given, dyn2);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("alpha0 %.6f deg -> longitude %.6f deg (%.1f s); TLI dt %.3e s\n",
              site.perigee_to_site_angle_rad * c::kRadToDeg,
              ref.landing_longitude_rad * c::kRadToDeg, seconds, ref.tli_time - site.tli_time);
  // Converged (cost < 1e-8 km^2: each |r| < 1.5e-4 km).
  for (double r : ref.final_residual_km) EXPECT_LT(std::abs(r), 1.5e-4);
  // Issue 14's acceptance: the same site longitude within 0.01 deg.
  constexpr double kLongitudeTolDeg = 0.01;
  EXPECT_NEAR(ref.landing_longitude_rad * c::kRadToDeg, -169.15, kLongitudeTolDeg);
  // alpha0 measured on the result is the one given: the residuals bound the site's position in
  // the plane to 1.5e-4 km, 2.4e-8 rad; the entry conic's perigee (which the residual uses) and
  // the integrated one differ by the Moon's and Sun's pull over ~130 s, ~1e-8 rad: 1e-6 rad.
  EXPECT_NEAR(ref.perigee_to_site_angle_rad, site.perigee_to_site_angle_rad, 1e-6);
  // 0.01 deg of Earth rotation is 2.4 s of epoch: the TLI time within that.
  EXPECT_NEAR(ref.tli_time, site.tli_time, kLongitudeTolDeg * c::kDegToRad / c::kEarthRotationRate);
}

TEST(CircumlunarReference, UnreachableLatitudeNamesTheBand) {
  CircumlunarSpec spec = LevineSpec();
  spec.site = models::LandingSite::FromGeodetic(60.0 * c::kDegToRad, 0.0);
  spec.perigee_to_site_angle_rad = 40.0 * c::kDegToRad;
  const CircumlunarDynamics dyn = MakeCircumlunarDynamics(spec, PropagatorOptions{});
  try {
    TargetCircumlunar(spec, dyn);
    FAIL() << "latitude 60 deg targeted";
  } catch (const UnreachableGeometry& e) {
    const std::string what = e.what();
    std::printf("%s\n", what.c_str());
    EXPECT_EQ(what.find('\n'), std::string::npos);  // one line
    EXPECT_NE(what.find("latitude 60.0 deg is not reachable: for TLI within \u00b11 day of "
                        "1968-12-21T15:41:00"),
              std::string::npos);
    // The return plane lies near the Moon's orbit plane (inclined 18 to 29 deg to the equator)
    // tilted by the flyby: a band between 10 and 40 deg.
    EXPECT_GT(e.reachable_latitude_deg(), 10.0);
    EXPECT_LT(e.reachable_latitude_deg(), 40.0);
  }
}

}  // namespace
}  // namespace lincov::transition
