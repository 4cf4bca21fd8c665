#include "transition/circumlunar_reference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "models/constants.h"
#include "models/kepler.h"
#include "models/time_scales.h"
#include "tests/targeting_checks.h"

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

// The shipped scenario's geometry (configs/levine1963.yaml): latitude -10 deg, alpha0 43.9 deg,
// TLI within +-3 days of the guess; the longitude is solved.
CircumlunarSpec ShippedSpec(double alpha0_deg = 43.9) {
  CircumlunarSpec spec = LevineSpec();
  spec.site = models::LandingSite::FromGeodetic(-10.0 * c::kDegToRad, 0.0);
  spec.perigee_to_site_angle_rad = alpha0_deg * c::kDegToRad;
  spec.epoch_search_window_s = 3.0 * c::kSecondsPerDay;
  return spec;
}

// The targeting's unknowns at a reference (CircumlunarUnknowns).
CircumlunarUnknowns UnknownsOf(const CircumlunarSpec& spec, const CircumlunarReference& ref) {
  return {(ref.tli_time - spec.tli_epoch_guess_tdb) / c::kSecondsPerHour, ref.tli_position_angle,
          ref.tli_speed,
          spec.perigee_to_site_angle_rad ? ref.landing_longitude_rad : ref.entry_range_angle};
}

// Largest column-wise relative difference between the variational Jacobian and central
// differences of the full residuals (each a six-day propagation with its events) at u.
double JacobianMismatch(const CircumlunarSpec& spec, const CircumlunarDynamics& dyn,
                        const CircumlunarUnknowns& u, bool guess) {
  std::array<double, 16> jv{};
  CircumlunarTargetingResiduals(spec, dyn, u, guess, &jv);
  // Steps large against the residuals' integration noise (<~1e-4 km: each column then moves the
  // residuals by >= ~10 km, noise ~1e-5 relative) and small against their curvature (the TLI
  // state is ~1e4 times more sensitive than a TEI state: theta and speed steps 1e-7 move the
  // return by ~10-100 km of 6500-400,000 km): 1e-3 h (3.6 s) of epoch, 1e-7 rad of theta,
  // 1e-7 km/s, 1e-4 rad of phi / longitude (0.64 km at the Earth's surface).
  return lincov::testing::JacobianMismatch(
      [&](const CircumlunarUnknowns& x) {
        return CircumlunarTargetingResiduals(spec, dyn, x, guess);
      },
      jv, u, {1e-3, 1e-7, 1e-7, 1e-4}, guess ? "guess" : "final");
}

TEST(CircumlunarReference, VariationalJacobianMatchesCentralDifferences) {
  // The solves' Jacobian (Phi from the state + STM propagation to perilune and on to the end
  // event, the events' first-order motion along the flow, the TLI state's epoch derivative)
  // against central differences of the full residuals, site given (phi the fourth unknown) and
  // geometry given (the longitude), final and guess residuals. Tolerance 1e-3: the central
  // differences' own error (integration noise <~1e-4 km over column changes of >= ~10 km; the
  // truncation below that) with a margin (measured: 5.8e-5 at most, epoch column). A missing
  // term is far larger: without the entry event's motion (tau_e = 0) the targeting itself no
  // longer converges (checked: 60 iterations, final cost 6e5 km^2).
  constexpr double kTol = 1e-3;
  const CircumlunarSpec site = LevineSpec();
  const CircumlunarDynamics dyn = MakeCircumlunarDynamics(site, PropagatorOptions{});
  const CircumlunarReference ref = TargetCircumlunar(site, dyn);
  EXPECT_LT(JacobianMismatch(site, dyn, UnknownsOf(site, ref), false), kTol);
  EXPECT_LT(JacobianMismatch(site, dyn, UnknownsOf(site, ref), true), kTol);
  CircumlunarSpec given = site;
  given.perigee_to_site_angle_rad = ref.perigee_to_site_angle_rad;
  EXPECT_LT(JacobianMismatch(given, dyn, UnknownsOf(given, ref), false), kTol);
}

TEST(CircumlunarReference, ResidualNoiseIsBelowTheConvergenceCriterion) {
  // The targeting's criterion (cost < 1e-7 km^2, circumlunar_reference.cc) rests on the
  // residuals' integration noise being far below it: at the site-given reference and the shipped
  // geometry the residuals along a line of 41 points 2e-11 rad / 6e-12 km/s apart (far inside the
  // linear range: the linear part moves them by ~1e-3 km in all) minus their linear part (the
  // variational Jacobian) are the noise. Bound 1.5e-4 km rms per residual: with all four at it
  // the cost floor 0.5 x 4 x (1.5e-4)^2 = 4.5e-8 km^2 is still below the criterion (measured
  // 7.9e-5 km on the range angle, site given; 1e-5 km or less on the others).
  constexpr double kNoiseBoundKm = 1.5e-4;
  constexpr int kHalf = 20;
  for (const CircumlunarSpec& spec : {LevineSpec(), ShippedSpec()}) {
    const CircumlunarDynamics dyn = MakeCircumlunarDynamics(spec, PropagatorOptions{});
    const CircumlunarReference ref = TargetCircumlunar(spec, dyn);
    const CircumlunarUnknowns u = UnknownsOf(spec, ref);
    std::array<double, 16> J{};
    CircumlunarTargetingResiduals(spec, dyn, u, false, &J);
    const std::array<double, 4> noise = lincov::testing::ResidualNoise(
        [&](const CircumlunarUnknowns& x) {
          return CircumlunarTargetingResiduals(spec, dyn, x, false);
        },
        J, u, {0.0, 2e-11, 6e-12, 0.0}, kHalf);
    for (int i = 0; i < 4; ++i) {
      const double rms = noise[i];
      std::printf("geometry given %d residual %d: noise %.2e km rms (linear part %.2e km)\n",
                  spec.perigee_to_site_angle_rad.has_value(), i, rms,
                  std::abs(J[i * 4 + 1] * 2 * kHalf * 2e-11 + J[i * 4 + 2] * 2 * kHalf * 6e-12));
      EXPECT_LT(rms, kNoiseBoundKm) << "residual " << i;
    }
  }
}

TEST(CircumlunarReference, StartFromAnotherGeometryGivesTheSameBits) {
  // Steps 1-2 (the free return at the guessed epoch, residuals 1-2 only) do not depend on the
  // site or alpha0: a targeting at alpha0 = 50 deg started from the shipped (43.9 deg)
  // targeting's start is the targeting without it, bit for bit; a start solved for another
  // perigee radius does not fit and is not used (again the same bits as without).
  const CircumlunarSpec a = ShippedSpec();
  const CircumlunarSpec b = ShippedSpec(50.0);
  const CircumlunarDynamics dyn = MakeCircumlunarDynamics(a, PropagatorOptions{});
  const CircumlunarReference ref_a = TargetCircumlunar(a, dyn);
  ASSERT_TRUE(ref_a.start.Fits(b));
  const CircumlunarReference fresh = TargetCircumlunar(b, dyn);
  const CircumlunarReference started = TargetCircumlunar(b, dyn, &ref_a.start);
  EXPECT_EQ(started.tli_time, fresh.tli_time);
  EXPECT_EQ(started.tli_state, fresh.tli_state);
  EXPECT_EQ(started.landing_longitude_rad, fresh.landing_longitude_rad);
  EXPECT_EQ(started.ceres_report, fresh.ceres_report);
  CircumlunarTargetingStart other = ref_a.start;
  other.perigee_radius_km += 1.0;
  EXPECT_FALSE(other.Fits(b));
  other.theta_rad += 0.5;  // would lead elsewhere if it were used
  const CircumlunarReference refused = TargetCircumlunar(b, dyn, &other);
  EXPECT_EQ(refused.tli_state, fresh.tli_state);
}

TEST(CircumlunarReference, SharedEphemerisIsUsedWhereItCoversTheSpan) {
  // MakeCircumlunarDynamics reuses a table that covers its span (the geometry study's points
  // share the scenario's) and builds its own where it does not.
  const CircumlunarSpec spec = ShippedSpec();
  const CircumlunarDynamics a = MakeCircumlunarDynamics(spec, PropagatorOptions{});
  const CircumlunarDynamics b = MakeCircumlunarDynamics(spec, PropagatorOptions{}, a.ephemeris);
  EXPECT_EQ(b.ephemeris.get(), a.ephemeris.get());
  CircumlunarSpec later = spec;
  later.tli_epoch_guess_tdb += 10.0 * c::kSecondsPerDay;
  const CircumlunarDynamics d = MakeCircumlunarDynamics(later, PropagatorOptions{}, a.ephemeris);
  EXPECT_NE(d.ephemeris.get(), a.ephemeris.get());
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
  // Residuals: the convergence criterion (cost < 1e-7 km^2 -> each |r| < 4.5e-4 km).
  for (double r : ref.final_residual_km) EXPECT_LT(std::abs(r), 4.5e-4);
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
  // Converged (cost < 1e-7 km^2: each |r| < 4.5e-4 km).
  for (double r : ref.final_residual_km) EXPECT_LT(std::abs(r), 4.5e-4);
  // Issue 14's acceptance: the same site longitude within 0.01 deg.
  constexpr double kLongitudeTolDeg = 0.01;
  EXPECT_NEAR(ref.landing_longitude_rad * c::kRadToDeg, -169.15, kLongitudeTolDeg);
  // alpha0 measured on the result is the one given: the residuals bound the site's position in
  // the plane to 4.5e-4 km, 7e-8 rad; the entry conic's perigee (which the residual uses) and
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
