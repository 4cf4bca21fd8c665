#include "models/ephemeris.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "models/constants.h"
#include "models/time_scales.h"
#include "tests/models/low_precision_ephemeris.h"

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

// Angle between two directions, arcsec (atan2 of cross and dot: accurate at small angles).
double AngleArcsec(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / testing::meeus::kArcsec;
}

// Epochs: the three seeds' flights (circumlunar 1968-69, lunar return 1969, Mars 1971) and the
// ends of a wider span, every 5 h 17 min over 30 days from each (samples a lunar month).
std::vector<double> OracleEpochs() {
  std::vector<double> out;
  for (const char* iso : {"1965-03-01T00:00:00", "1969-07-16T13:32:00", "1971-11-14T00:00:00"}) {
    const double t0 = UtcIsoToTdbSeconds(iso);
    for (double t = t0; t < t0 + 30.0 * constants::kSecondsPerDay; t += 19020.0) out.push_back(t);
  }
  return out;
}

// Oracle: Meeus's printed series (tests/models/low_precision_ephemeris.h, no shared code). Its
// accuracy, measured over the epochs: Moon 47 arcsec in direction and 23 km in distance (the
// truncation to the largest terms; the dropped ones are < 7 arcsec each), Sun 24 arcsec and
// 6e-5 au (the low-accuracy formula ignores the Earth's motion about the Earth-Moon barycentre,
// 3.1e-5 au alone, and the planets). Bounds about twice that: Moon 90 arcsec and 40 km, Sun 60
// arcsec and 1e-4 au. A frame error moves the direction by far more (power check in the next
// tests): ecliptic for equatorial axes by up to 23.4 deg, mean-of-date for J2000 by the
// precession since 2000 (~0.4 deg in 1969), x/y swapped by tens of degrees.
constexpr double kMoonDirectionArcsec = 90.0;
constexpr double kMoonDistanceKm = 40.0;
constexpr double kSunDirectionArcsec = 60.0;
constexpr double kSunDistanceAu = 1e-4;

TEST(Ephemeris, MoonAndSunDirectionsMatchMeeus) {
  double worst_moon = 0, worst_moon_km = 0, worst_sun = 0, worst_sun_au = 0;
  for (double t : OracleEpochs()) {
    const Vector3d moon = MoonStateErfa(t).r, moon_m = testing::LowPrecisionMoon(t);
    const Vector3d sun = SunStateErfa(t).r, sun_m = testing::LowPrecisionSun(t);
    worst_moon = std::max(worst_moon, AngleArcsec(moon, moon_m));
    worst_moon_km = std::max(worst_moon_km, std::abs(moon.norm() - moon_m.norm()));
    worst_sun = std::max(worst_sun, AngleArcsec(sun, sun_m));
    worst_sun_au = std::max(worst_sun_au, std::abs(sun.norm() - sun_m.norm()) / constants::kAuKm);
  }
  std::printf("vs Meeus: Moon %.1f arcsec %.2f km, Sun %.1f arcsec %.2e au\n", worst_moon,
              worst_moon_km, worst_sun, worst_sun_au);
  EXPECT_LT(worst_moon, kMoonDirectionArcsec);
  EXPECT_LT(worst_moon_km, kMoonDistanceKm);
  EXPECT_LT(worst_sun, kSunDirectionArcsec);
  EXPECT_LT(worst_sun_au, kSunDistanceAu);
}

// The table the integrator queries (not only the ERFA call it is fitted to) against the same
// independent oracle, over the lunar return's span.
TEST(Ephemeris, ChebyshevTableDirectionsMatchMeeus) {
  const double t0 = UtcIsoToTdbSeconds("1969-07-22T05:00:00");
  const EphemerisTable table(t0 - constants::kSecondsPerDay, t0 + 4 * constants::kSecondsPerDay);
  for (double t = t0 - 86000.0; t < t0 + 4 * 86400.0; t += 3917.0) {
    EXPECT_LT(AngleArcsec(table.Position(Body::kMoon, t), testing::LowPrecisionMoon(t)),
              kMoonDirectionArcsec);
    EXPECT_LT(AngleArcsec(table.Position(Body::kSun, t), testing::LowPrecisionSun(t)),
              kSunDirectionArcsec);
  }
}

// Power: the oracle's bound rejects each frame mix-up it is meant to catch (so a bug of that kind
// in models/ephemeris fails the test above, which takes the worst epoch): the Moon in ecliptic
// axes, in mean axes of date (precession dropped), with x and y swapped; the Sun in ecliptic
// axes. A mix-up is small where the body is near the rotation's axis (the equinox line for the
// obliquity), so the assertion is on the worst epoch, as the test above is.
TEST(Ephemeris, FrameMixUpsAreFarOutsideTheBounds) {
  using testing::meeus::Centuries;
  double ecliptic = 0, swapped = 0, of_date = 0, sun_ecliptic = 0;
  for (double t : OracleEpochs()) {
    const double T = Centuries(t);
    // Equatorial -> ecliptic axes of date.
    const Eigen::Matrix3d to_ecliptic =
        Eigen::AngleAxisd(-testing::meeus::MeanObliquity(T), Vector3d::UnitX()).toRotationMatrix();
    const Vector3d moon = MoonStateErfa(t).r;
    const Vector3d oracle = testing::LowPrecisionMoon(t);
    ecliptic = std::max(ecliptic, AngleArcsec(to_ecliptic * moon, oracle));
    swapped = std::max(swapped, AngleArcsec(Vector3d(moon.y(), moon.x(), moon.z()), oracle));
    of_date = std::max(of_date, AngleArcsec(testing::meeus::PrecessionFromJ2000(T) * moon, oracle));
    sun_ecliptic = std::max(
        sun_ecliptic, AngleArcsec(to_ecliptic * SunStateErfa(t).r, testing::LowPrecisionSun(t)));
  }
  EXPECT_GT(ecliptic, 100 * kMoonDirectionArcsec);     // ~23 deg
  EXPECT_GT(swapped, 100 * kMoonDirectionArcsec);      // tens of deg
  EXPECT_GT(of_date, 10 * kMoonDirectionArcsec);       // ~0.4 deg in 1969
  EXPECT_GT(sun_ecliptic, 100 * kSunDirectionArcsec);  // ~23 deg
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

// Oracle: Position itself. Positions evaluates both bodies in one pass with the same operations
// per axis, so the results are bit for bit Position's (EXPECT_EQ, no tolerance): a pass that
// used the Sun's coefficients for the Moon's axis, the wrong segment, or the wrong axis stride
// fails by kilometres.
TEST(Ephemeris, PositionsInOnePassAreBitIdenticalToEachBody) {
  const double t0 = UtcIsoToTdbSeconds("1969-07-22T05:00:00");
  const EphemerisTable table(t0 - constants::kSecondsPerDay, t0 + 4 * constants::kSecondsPerDay);
  for (double t = t0 - 86000.0; t < t0 + 4 * 86400.0; t += 977.0) {
    Vector3d moon, sun;
    table.Positions(t, &moon, &sun);
    EXPECT_EQ(moon, table.Position(Body::kMoon, t)) << t;
    EXPECT_EQ(sun, table.Position(Body::kSun, t)) << t;
  }
  Vector3d moon, sun;
  EXPECT_THROW(table.Positions(t0 + 5 * constants::kSecondsPerDay, &moon, &sun), std::out_of_range);
}

TEST(Ephemeris, OutsideSpanThrows) {
  const EphemerisTable table(0.0, constants::kSecondsPerDay);
  EXPECT_THROW(table.Position(Body::kMoon, -1.0), std::out_of_range);
  EXPECT_THROW(table.Position(Body::kMoon, constants::kSecondsPerDay + 1.0), std::out_of_range);
}

}  // namespace
}  // namespace lincov::models
