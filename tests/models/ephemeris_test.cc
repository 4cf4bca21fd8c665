#include "models/ephemeris.h"

#include <gtest/gtest.h>

#include "models/constants.h"
#include "models/time_scales.h"

namespace lincov::models {
namespace {

// Oracle: the Moon's geocentric distance always lies between about 356,400 km (closest perigee)
// and 406,700 km (farthest apogee) (Meeus, Astronomical Algorithms, ch. 50). On 1969-07-22 it was
// ~370,000-400,000 km; we test the physical range, which the series must respect.
TEST(Ephemeris, EarthMoonDistanceOnEpochDateWithinKnownRange) {
  const double t = UtcIsoToTdbSeconds("1969-07-22T05:00:00");
  for (int h = 0; h < 72; h += 6) {
    const double d = MoonStateErfa(t + h * constants::kSecondsPerHour).r.norm();
    EXPECT_GT(d, 356000.0);
    EXPECT_LT(d, 407000.0);
  }
}

// Oracle: Earth-Sun distance between perihelion 0.98329 au and aphelion 1.01671 au.
TEST(Ephemeris, SunDistanceWithinPerihelionAphelion) {
  const double t = UtcIsoToTdbSeconds("1969-07-22T05:00:00");
  const double d = SunStateErfa(t).r.norm() / constants::kAuKm;
  EXPECT_GT(d, 0.9832);
  EXPECT_LT(d, 1.0168);
  // Early July is aphelion: within 0.1 % of 1.0167 au.
  EXPECT_NEAR(d, 1.0165, 1e-3);
}

// Oracle: ERFA's own velocity output vs the finite difference of its positions (checks units,
// au/d -> km/s) — a 60 s central difference of the Moon's orbit has error ~ a h^2 / 6 ~ 1e-11
// km/s. eraMoon98's velocity is a separate truncated series: measured 3e-6 km/s (3 mm/s) from the
// derivative of its own positions, so the bound is 1e-5 km/s (a unit error would be 1e3 off).
TEST(Ephemeris, ErfaVelocityMatchesPositionDerivative) {
  const double t = UtcIsoToTdbSeconds("1969-07-22T05:00:00");
  const double h = 60.0;
  const Vector3d fd = (MoonStateErfa(t + h).r - MoonStateErfa(t - h).r) / (2 * h);
  EXPECT_LT((fd - MoonStateErfa(t).v).norm(), 1e-5);
}

// Oracle: the direct ERFA series. Chebyshev fit of degree 14 on half-day pieces: the Moon's
// position is analytic with dominant period 27.3 d, so the truncation error is ~1e-9 of the
// distance; we require 1e-5 km (1 cm), far below the series' own accuracy, and 1e-10 km/s.
TEST(Ephemeris, ChebyshevTableReproducesErfa) {
  const double t0 = UtcIsoToTdbSeconds("1969-07-22T05:00:00");
  const EphemerisTable table(t0 - constants::kSecondsPerDay, t0 + 4 * constants::kSecondsPerDay);
  double worst_r = 0, worst_v = 0, worst_sun = 0;
  for (double t = t0 - 86000.0; t < t0 + 4 * 86400.0; t += 977.0) {
    const BodyState direct = MoonStateErfa(t);
    const BodyState fit = table.State(Body::kMoon, t);
    worst_r = std::max(worst_r, (direct.r - fit.r).norm());
    worst_r = std::max(worst_r, (direct.r - table.Position(Body::kMoon, t)).norm());
    // The table's velocity is the derivative of its position polynomial, so compare it with the
    // derivative of ERFA's positions (central difference, 10 s: error ~1e-12 km/s).
    const Vector3d fd_v = (MoonStateErfa(t + 10.0).r - MoonStateErfa(t - 10.0).r) / 20.0;
    worst_v = std::max(worst_v, (fd_v - fit.v).norm());
    worst_sun = std::max(worst_sun, (SunStateErfa(t).r - table.Position(Body::kSun, t)).norm());
  }
  EXPECT_LT(worst_r, 1e-5);
  // Differentiating the fit amplifies its error by ~degree^2 / half-segment: measured 1.4e-8 km/s;
  // bound 1e-7 km/s (0.1 mm/s), 30x below the 3 mm/s inconsistency of ERFA's own velocity series.
  EXPECT_LT(worst_v, 1e-7);
  EXPECT_LT(worst_sun, 1e-3);
}

TEST(Ephemeris, OutsideSpanThrows) {
  const EphemerisTable table(0.0, constants::kSecondsPerDay);
  EXPECT_THROW(table.Position(Body::kMoon, -1.0), std::out_of_range);
  EXPECT_THROW(table.Position(Body::kMoon, constants::kSecondsPerDay + 1.0), std::out_of_range);
}

}  // namespace
}  // namespace lincov::models
