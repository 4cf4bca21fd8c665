#include "transition/circumlunar_reference.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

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
  // Oracle: the textbook value 66,100-66,200 km for the mean distance 384,400 km (Bate, Mueller
  // & White, Fundamentals of Astrodynamics, Table 7.1: 66,300 km with their masses); 1 % covers
  // the differing mass ratios.
  EXPECT_NEAR(LaplaceSphereOfInfluence(384400.0), 66200.0, 662.0);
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

}  // namespace
}  // namespace lincov::transition
