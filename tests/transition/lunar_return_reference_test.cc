#include "transition/lunar_return_reference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "models/constants.h"
#include "models/time_scales.h"
#include "tests/targeting_checks.h"

namespace lincov::transition {
namespace {

namespace c = lincov::constants;

// Half a synodic month (29.53 d / 2): the widest epoch window the targeting supports.
constexpr double kHalfLunarMonthS = 14.8 * 86400.0;

// The spec lincov/lunar_return/lunar_return.cc MakeLunarReturnSpec builds from
// configs/mclean1966_apollo11_site.yaml (reference section; the site-given geometry).
LunarReturnSpec McLeanSpec(double latitude_deg = 13.3, double longitude_deg = -169.15) {
  LunarReturnSpec spec;
  spec.tei_epoch_guess_tdb = models::UtcIsoToTdbSeconds("1969-07-22T05:00:00");
  spec.parking_radius_km = c::kRadiusMoon + 110.0;
  spec.tei_to_entry_s = 57.6 * c::kSecondsPerHour;
  spec.entry_radius_km = c::kEntryRadius;
  spec.perigee_radius_km = c::kRadiusEarth + 38.0;
  spec.site =
      models::LandingSite::FromGeodetic(latitude_deg * c::kDegToRad, longitude_deg * c::kDegToRad);
  spec.phi_guess_rad = 0.4;
  return spec;
}

struct Timed {
  LunarReturnReference ref;
  double seconds{0.0};
};

Timed Target(const LunarReturnSpec& spec) {
  const LunarReturnDynamics dyn = MakeLunarReturnDynamics(spec, PropagatorOptions{}, true, true);
  const auto start = std::chrono::steady_clock::now();
  Timed t;
  t.ref = TargetLunarReturn(spec, dyn);
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return t;
}

void ExpectConverged(const LunarReturnReference& ref) {
  // The convergence criterion: cost < 1e-6 km^2, so each |r_i| < sqrt(2e-6) = 1.42e-3 km.
  for (double r : ref.final_residual_km) EXPECT_LT(std::abs(r), 1.42e-3);
}

TEST(LunarReturnReference, SiteGivenRoundTripsThroughPhi) {
  const Timed site = Target(McLeanSpec());
  ExpectConverged(site.ref);
  EXPECT_NEAR(site.ref.landing_longitude_rad * c::kRadToDeg, -169.15, 1e-12);

  LunarReturnSpec spec = McLeanSpec();
  spec.site = models::LandingSite::FromGeodetic(13.3 * c::kDegToRad, 0.0);  // longitude unknown
  spec.entry_range_angle_rad = site.ref.entry_range_angle;
  const Timed given = Target(spec);
  ExpectConverged(given.ref);
  std::printf("site given: phi %.6f rad (%.2f s); phi given: longitude %.6f deg (%.2f s)\n",
              site.ref.entry_range_angle, site.seconds,
              given.ref.landing_longitude_rad * c::kRadToDeg, given.seconds);
  // Issue 14's acceptance: the same site longitude within 0.01 deg.
  constexpr double kLongitudeTolDeg = 0.01;
  EXPECT_NEAR(given.ref.landing_longitude_rad * c::kRadToDeg, -169.15, kLongitudeTolDeg);
  EXPECT_NEAR(given.ref.entry_range_angle, site.ref.entry_range_angle, 1e-15);
  // What 0.01 deg of longitude implies for the TEI state: the same site reached with the Earth
  // turned by 0.01 deg, i.e. TEI moved by at most 0.01 deg / omega = 2.4 s, along which the TEI
  // state moves by |v| dt (position) and by the Moon's pull at the parking radius times dt
  // (velocity, GM_moon / r^2 = 1.44e-3 km/s^2).
  const double dt = kLongitudeTolDeg * c::kDegToRad / c::kEarthRotationRate;
  EXPECT_NEAR(given.ref.tei_time, site.ref.tei_time, dt);
  const Vector6d d = given.ref.tei_state - site.ref.tei_state;
  const double v_tei = site.ref.tei_state.tail<3>().norm();
  const double a_moon = c::kGmMoon / std::pow(McLeanSpec().parking_radius_km, 2);
  EXPECT_LT(d.head<3>().norm(), v_tei * dt);
  EXPECT_LT(d.tail<3>().norm(), a_moon * dt);
  std::printf("round trip: dt %.3e s, |dr| %.3e km, |dv| %.3e km/s\n",
              given.ref.tei_time - site.ref.tei_time, d.head<3>().norm(), d.tail<3>().norm());
}

// The unknowns of a targeted reference (TargetingUnknowns): epoch offset, theta, speed, and phi
// (site given) or the longitude (geometry given).
TargetingUnknowns UnknownsOf(const LunarReturnSpec& spec, const LunarReturnReference& ref) {
  return {(ref.tei_time - spec.tei_epoch_guess_tdb) / c::kSecondsPerHour, ref.tei_position_angle,
          ref.tei_speed_mci,
          spec.entry_range_angle_rad ? ref.landing_longitude_rad : ref.entry_range_angle};
}

// Largest column-wise relative difference between the variational Jacobian and central
// differences of the full residuals (each a 57.6 h propagation) at u.
double JacobianMismatch(const LunarReturnSpec& spec, const LunarReturnDynamics& dyn,
                        const TargetingUnknowns& u, bool approach) {
  std::array<double, 16> jv{};
  TargetingResiduals(spec, dyn, u, approach, &jv);
  // Steps large against the residuals' integration noise (~1e-4 km: each column then moves the
  // residuals by >= ~1 km, noise ~1e-4 relative) and small against their curvature: 1e-3 h
  // (3.6 s) of epoch, 1e-6 rad of theta (~2 mm at TEI, ~1 km at entry), 1e-6 km/s, 1e-4 rad of
  // phi / longitude (0.64 km at the Earth's surface).
  return lincov::testing::JacobianMismatch(
      [&](const TargetingUnknowns& x) { return TargetingResiduals(spec, dyn, x, approach); }, jv, u,
      {1e-3, 1e-6, 1e-6, 1e-4}, approach ? "approach" : "final");
}

TEST(LunarReturnReference, VariationalJacobianMatchesCentralDifferences) {
  // The solves' Jacobian (Phi from the state + STM propagation, the chain rule through the end
  // state, the TEI state's epoch derivative) against central differences of the full residuals,
  // site given (phi the fourth unknown) and geometry given (the longitude), final and approach
  // residuals. Tolerance 1e-3: the central differences' own error, largest on the theta column
  // (noise ~2e-4 km rms per residual, ResidualNoiseIsBelowTheConvergenceCriterion, over a
  // difference of 2 h |J| = 2e-6 x 4.7e5 = 0.94 km: ~3e-4; truncation h^2 terms below that),
  // with a margin of 3 (measured: 3.4e-4 on that column, <= 6e-5 on the others). A missing term
  // is far larger: without the f(t_e) - Phi f(t0) of the epoch column the targeting itself no
  // longer converges (checked).
  constexpr double kTol = 1e-3;
  const LunarReturnSpec site = McLeanSpec();
  const LunarReturnDynamics dyn = MakeLunarReturnDynamics(site, PropagatorOptions{}, true, true);
  const LunarReturnReference ref = TargetLunarReturn(site, dyn);
  EXPECT_LT(JacobianMismatch(site, dyn, UnknownsOf(site, ref), false), kTol);
  EXPECT_LT(JacobianMismatch(site, dyn, UnknownsOf(site, ref), true), kTol);
  LunarReturnSpec given = site;
  given.entry_range_angle_rad = ref.entry_range_angle;
  EXPECT_LT(JacobianMismatch(given, dyn, UnknownsOf(given, ref), false), kTol);
}

TEST(LunarReturnReference, ResidualNoiseIsBelowTheConvergenceCriterion) {
  // The targeting's criterion (cost < 1e-6 km^2, lunar_return_reference.cc) rests on the
  // residuals' integration noise being far below it: at three geometries the residuals along a
  // line of 41 points 1e-11 rad / 3e-12 km/s apart (far inside the linear range: the linear part
  // moves them by ~2e-4 km in all) minus their linear part (the variational Jacobian) are the
  // noise. Bound 5e-4 km rms per residual: with the two noisy ones at it, the cost floor
  // 0.5 x 2 x (5e-4)^2 = 2.5e-7 km^2 is still 4 times below the criterion (measured 1e-4 to
  // 2.1e-4 km on residuals 1 and 4, ~2e-6 km on the perigee radius, ~3e-10 km out of plane).
  constexpr double kNoiseBoundKm = 5e-4;
  constexpr int kHalf = 20;
  for (double phi : {0.9, 1.0, 1.1}) {
    LunarReturnSpec spec = McLeanSpec(25.0, 0.0);
    spec.entry_range_angle_rad = phi;
    const LunarReturnDynamics dyn = MakeLunarReturnDynamics(spec, PropagatorOptions{}, true, true);
    const LunarReturnReference ref = TargetLunarReturn(spec, dyn);
    const TargetingUnknowns u = UnknownsOf(spec, ref);
    std::array<double, 16> J{};
    TargetingResiduals(spec, dyn, u, false, &J);
    const std::array<double, 4> noise = lincov::testing::ResidualNoise(
        [&](const TargetingUnknowns& x) { return TargetingResiduals(spec, dyn, x, false); }, J, u,
        {0.0, 1e-11, 3e-12, 0.0}, kHalf);
    for (int i = 0; i < 4; ++i) {
      const double rms = noise[i];
      std::printf("phi %.2f residual %d: noise %.2e km rms\n", phi, i, rms);
      EXPECT_LT(rms, kNoiseBoundKm) << "phi " << phi << " residual " << i;
    }
  }
}

TEST(LunarReturnReference, StartFromAnotherGeometryGivesTheSameBits) {
  // Steps 1-2 (patched-conic guess, 2x2 solve at the guessed epoch) do not depend on the site or
  // phi: a targeting at phi = 0.9 started from a phi = 1.0 targeting's TargetingStart is the
  // targeting without it, bit for bit; a start solved for another perigee radius does not fit
  // and is not used (again the same bits as without).
  LunarReturnSpec a = McLeanSpec(25.0, 0.0);
  a.entry_range_angle_rad = 1.0;
  LunarReturnSpec b = a;
  b.entry_range_angle_rad = 0.9;
  const LunarReturnDynamics dyn = MakeLunarReturnDynamics(a, PropagatorOptions{}, true, true);
  const LunarReturnReference ref_a = TargetLunarReturn(a, dyn);
  ASSERT_TRUE(ref_a.start.Fits(b));
  const LunarReturnReference fresh = TargetLunarReturn(b, dyn);
  const LunarReturnReference started = TargetLunarReturn(b, dyn, &ref_a.start);
  EXPECT_EQ(started.tei_time, fresh.tei_time);
  EXPECT_EQ(started.tei_state, fresh.tei_state);
  EXPECT_EQ(started.landing_longitude_rad, fresh.landing_longitude_rad);
  EXPECT_EQ(started.ceres_report, fresh.ceres_report);
  TargetingStart other = ref_a.start;
  other.perigee_radius_km += 1.0;
  EXPECT_FALSE(other.Fits(b));
  other.theta_rad += 0.5;  // would lead elsewhere if it were used
  const LunarReturnReference refused = TargetLunarReturn(b, dyn, &other);
  EXPECT_EQ(refused.tei_state, fresh.tei_state);
}

TEST(LunarReturnReference, SharedEphemerisIsUsedWhereItCoversTheSpan) {
  // MakeLunarReturnDynamics reuses a table that covers its span (the geometry study's points
  // and sweeps share one) and builds its own where it does not.
  const LunarReturnSpec spec = McLeanSpec();
  const LunarReturnDynamics first = MakeLunarReturnDynamics(spec, PropagatorOptions{}, true, true);
  const LunarReturnDynamics shared =
      MakeLunarReturnDynamics(spec, PropagatorOptions{}, true, true, first.ephemeris);
  EXPECT_EQ(shared.ephemeris.get(), first.ephemeris.get());
  LunarReturnSpec later = spec;
  later.tei_epoch_guess_tdb += 10.0 * c::kSecondsPerDay;
  const LunarReturnDynamics own =
      MakeLunarReturnDynamics(later, PropagatorOptions{}, true, true, first.ephemeris);
  EXPECT_NE(own.ephemeris.get(), first.ephemeris.get());
  EXPECT_LE(own.ephemeris->begin(), later.tei_epoch_guess_tdb - later.epoch_search_window_s);
}

TEST(LunarReturnReference, EquatorialSiteResolvesWithinALunarMonth) {
  // Latitude 0 at the shipped longitude: no TEI within the default +-1 day (refused with the
  // band, as below), some TEI within +-14.8 days.
  LunarReturnSpec spec = McLeanSpec(0.0);
  EXPECT_THROW(Target(spec), UnreachableGeometry);
  spec.epoch_search_window_s = kHalfLunarMonthS;
  const Timed t = Target(spec);
  ExpectConverged(t.ref);
  std::printf("latitude 0: TEI %s, phi %.4f rad (%.2f s)\n",
              models::TdbSecondsToIso(t.ref.tei_time).c_str(), t.ref.entry_range_angle, t.seconds);
  // The site landed at is the spec's: |D_L| below 1e-9 rad (rounding of the WGS84 conversion).
  EXPECT_NEAR(t.ref.landing_declination, 0.0, 1e-9);
  EXPECT_LE(std::abs(t.ref.tei_time - spec.tei_epoch_guess_tdb), kHalfLunarMonthS);
}

TEST(LunarReturnReference, UnreachableLatitudeNamesTheBand) {
  LunarReturnSpec spec = McLeanSpec(60.0, 0.0);
  spec.entry_range_angle_rad = 0.8;
  spec.epoch_search_window_s = kHalfLunarMonthS;
  try {
    Target(spec);
    FAIL() << "latitude 60 deg targeted";
  } catch (const UnreachableGeometry& e) {
    const std::string what = e.what();
    std::printf("%s\n", what.c_str());
    EXPECT_EQ(what.find('\n'), std::string::npos);  // one line
    EXPECT_NE(what.find("latitude 60.0 deg is not reachable"), std::string::npos);
    EXPECT_NE(what.find("14.8 days of 1969-07-22T05:00:00"), std::string::npos);
    // The band is the return plane's inclination to the equator: the Moon's orbit plane in 1969
    // (the lunar node near 1969.0 gives 18.3 to 28.6 deg over 18.6 years; July 1969: ~27 deg)
    // plus the return's own tilt of a few deg: between 15 and 35 deg, and what() prints it.
    EXPECT_GT(e.reachable_latitude_deg(), 15.0);
    EXPECT_LT(e.reachable_latitude_deg(), 35.0);
    char band[32];
    std::snprintf(band, sizeof band, "within \u00b1%.1f deg", e.reachable_latitude_deg());
    EXPECT_NE(what.find(band), std::string::npos);
    EXPECT_TRUE(std::isnan(e.angle_min_rad()));
  }
}

TEST(LunarReturnReference, UnreachablePhiNamesTheRange) {
  // Latitude 25 deg is under the return plane within +-1 day of the shipped epoch, but only
  // 0.8 rad or more from the entry point (northbound) or ~2.2 rad (southbound): phi 0.3 rad is
  // refused with those ranges.
  LunarReturnSpec spec = McLeanSpec(25.0, 0.0);
  spec.entry_range_angle_rad = 0.3;
  try {
    Target(spec);
    FAIL() << "phi 0.3 rad at latitude 25 deg targeted";
  } catch (const UnreachableGeometry& e) {
    const std::string what = e.what();
    std::printf("%s\n", what.c_str());
    EXPECT_EQ(what.find('\n'), std::string::npos);  // one line
    EXPECT_NE(what.find("entry range angle phi 0.300 rad is not reachable at latitude 25.0 deg"),
              std::string::npos);
    EXPECT_NE(what.find("(northbound)"), std::string::npos);
    EXPECT_GT(e.angle_min_rad(), 0.3);
    EXPECT_LT(e.angle_max_rad(), c::kPi);
    // The latitude itself is in the band.
    EXPECT_GT(e.reachable_latitude_deg(), 25.0);
  }
}

// Issue 14's figures (run with --gtest_also_run_disabled_tests): at the shipped epoch and a
// one-month window, phi of the site at the shipped longitude, then the longitude solved back from
// that phi, and the time of each targeting.
TEST(LunarReturnReference, DISABLED_Figures) {
  for (double lat : {25.0, 0.0, -10.0, -30.0}) {
    LunarReturnSpec spec = McLeanSpec(lat);
    spec.epoch_search_window_s = kHalfLunarMonthS;
    try {
      const Timed site = Target(spec);
      spec.entry_range_angle_rad = site.ref.entry_range_angle;
      const Timed given = Target(spec);
      std::printf("lat %6.1f: TEI %s phi %.4f rad (%.2f s) -> longitude %.4f deg (%.2f s)\n", lat,
                  models::TdbSecondsToIso(site.ref.tei_time, "UTC", 0).c_str(),
                  site.ref.entry_range_angle, site.seconds,
                  given.ref.landing_longitude_rad * c::kRadToDeg, given.seconds);
      EXPECT_NEAR(given.ref.landing_longitude_rad * c::kRadToDeg, -169.15, 0.01);
    } catch (const UnreachableGeometry& e) {
      std::printf("lat %6.1f: %s\n", lat, e.what());
    }
  }
}

}  // namespace
}  // namespace lincov::transition
