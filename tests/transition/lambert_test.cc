#include "transition/lambert.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "models/constants.h"
#include "models/kepler.h"
#include "tests/test_util.h"

namespace lincov::transition {
namespace {

using constants::kDegToRad;
using constants::kGmEarth;
using constants::kGmSun;
using constants::kPi;
using lincov::testing::CompareMatrices;
using lincov::testing::Tolerance;

/// Round-trip tolerance against the universal-variable propagator (issue 9: 1e-9 relative). The
/// solver stops at |dx| < 1e-13 and the propagator is good to ~1e-13 relative, so 1e-9 leaves
/// four orders of margin for the loss of conditioning near 180 deg and for hyperbolic arcs.
constexpr double kRoundTripTol = 1e-9;

/// [r2; v2] from propagating [r1; v1] over tof: the independent two-body oracle.
/// backward = true propagates [r2; v2] back over tof and compares with [r1; v1] instead.
::testing::AssertionResult RoundTrip(const Vector3d& r1_in, const Vector3d& r2_in, double tof,
                                     double mu, const LambertSolution& s_in,
                                     bool backward = false) {
  LambertSolution s = s_in;
  Vector3d r1 = r1_in, r2 = r2_in;
  if (backward) {
    std::swap(r1, r2);
    std::swap(s.v1, s.v2);
    tof = -tof;
  }
  Vector6d x1;
  x1 << r1, s.v1;
  const Vector6d x2 = models::PropagateKepler(x1, tof, mu);
  Vector6d expected;
  expected << r2, s.v2;
  // Position relative to the largest radius of the two ends, velocity to the largest speed: the
  // propagator's own rounding scales with the largest terms of the arc (on a hyperbola from
  // 570000 km to 5000 km its Kepler equation cancels terms of order r1 to give r2; the two
  // independent propagators of models/kepler.h differ by ~3e-11 x r1 there).
  const double r_scale = std::max(r1.norm(), r2.norm());
  const double v_scale = std::max(s.v1.norm(), s.v2.norm());
  const double dr = (x2.head<3>() - r2).norm(), dv = (x2.tail<3>() - s.v2).norm();
  if (!(dr <= kRoundTripTol * r_scale) || !(dv <= kRoundTripTol * v_scale)) {
    return ::testing::AssertionFailure() << "round trip: |dr| = " << dr << " km (scale " << r_scale
                                         << "), |dv| = " << dv << " km/s (scale " << v_scale << ")";
  }
  return ::testing::AssertionSuccess();
}

// Vallado, Fundamentals of Astrodynamics and Applications (4th ed.), Example 7-5: r1 = 2.5 ER on
// the x axis, r2 = (1.9151111, 1.6069690, 0) ER, 76 min, short way. The book prints
// v1 = (2.058913, 2.915965, 0) and v2 = (-3.451565, 0.910315, 0) km/s for
// r2 = (12214.83899, 10249.46731, 0) km.
TEST(LambertTest, ValladoExample7_5) {
  const Vector3d r1(15945.34, 0.0, 0.0);
  const Vector3d r2(12214.83899, 10249.46731, 0.0);
  const double tof = 76.0 * 60.0;
  const LambertSolution s = SolveLambert(r1, r2, tof, kGmEarth, LambertWay::kShort);
  // Six printed decimals: the book's values are rounded to 5e-7 km/s; its universal-variable
  // iteration is converged to ~1e-6 (canonical units, 1e-6 tolerance on the universal anomaly),
  // so 2e-6 km/s is the resolution of the published numbers.
  constexpr double kPrintedTol = 2e-6;
  EXPECT_TRUE(CompareMatrices(s.v1, Vector3d(2.058913, 2.915965, 0.0), kPrintedTol));
  EXPECT_TRUE(CompareMatrices(s.v2, Vector3d(-3.451565, 0.910315, 0.0), kPrintedTol));
  EXPECT_TRUE(RoundTrip(r1, r2, tof, kGmEarth, s));
}

// Curtis, Orbital Mechanics for Engineering Students, Example 5.2 (mu = 398600 km^3/s^2):
// r1 = (5000, 10000, 2100), r2 = (-14600, 2500, 7000) km, 1 h, prograde;
// v1 = (-5.9925, 1.9254, 3.2456), v2 = (-3.3125, -4.1966, -0.38529) km/s.
TEST(LambertTest, CurtisExample5_2) {
  const Vector3d r1(5000.0, 10000.0, 2100.0);
  const Vector3d r2(-14600.0, 2500.0, 7000.0);
  constexpr double kMuCurtis = 398600.0;
  const LambertSolution s = SolveLambert(r1, r2, 3600.0, kMuCurtis, Vector3d::UnitZ());
  // Printed to 1e-4 km/s (five significant digits): half a unit of the last digit, 5e-5.
  constexpr double kPrintedTol = 5e-5;
  EXPECT_TRUE(CompareMatrices(s.v1, Vector3d(-5.9925, 1.9254, 3.2456), kPrintedTol));
  EXPECT_TRUE(CompareMatrices(s.v2, Vector3d(-3.3125, -4.1966, -0.38529), kPrintedTol));
  EXPECT_TRUE(RoundTrip(r1, r2, 3600.0, kMuCurtis, s));
}

// Izzo 2015 eq. (19) and the parabolic time (his eq. for x = 1): T(0) = acos(l) + l sqrt(1 - l^2),
// T(1) = 2 (1 - l^3) / 3. x = 1 exercises Battin's series, x = 0 the closed form.
TEST(LambertTest, TimeOfFlightAnalyticPoints) {
  for (double l : {-0.9, -0.3, 0.0, 0.4, 0.95}) {
    EXPECT_NEAR(lambert_internal::TimeOfFlight(0.0, l), std::acos(l) + l * std::sqrt(1 - l * l),
                1e-14)
        << l;
    EXPECT_NEAR(lambert_internal::TimeOfFlight(1.0, l), 2.0 * (1.0 - l * l * l) / 3.0, 1e-14) << l;
    // Closed form and series agree at the band edges (continuity; both are the same function of
    // x, so only rounding of the closed form near the parabola separates them: 1e-12).
    for (double x : {0.7745966692414834, 1.1832159566199232}) {
      const double below = lambert_internal::TimeOfFlight(x * (1 - 1e-15), l);
      const double above = lambert_internal::TimeOfFlight(x * (1 + 1e-15), l);
      EXPECT_NEAR(below, above, 1e-12 * std::abs(below)) << "x " << x << " l " << l;
    }
  }
}

/// A heliocentric-like geometry: r1 on x, r2 at angle dtheta about z, radius ratio 1.52.
struct Geometry {
  Vector3d r1, r2;
};
Geometry AtAngle(double dtheta_deg) {
  const double a = dtheta_deg * kDegToRad;
  const double r1 = constants::kAuKm, r2 = 1.52 * constants::kAuKm;
  // Tilted so that no component is trivially zero.
  const Matrix3d tilt = Eigen::AngleAxisd(0.4, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return {tilt * Vector3d(r1, 0, 0), tilt * Vector3d(r2 * std::cos(a), r2 * std::sin(a), 0)};
}
Vector3d TiltedPole() {
  return Eigen::AngleAxisd(0.4, Vector3d(1, 2, 3).normalized()).toRotationMatrix() *
         Vector3d::UnitZ();
}

// Round trips over transfer angles (short and long way, the sense of motion from the pole), times
// of flight from hyperbolic to slow elliptic arcs, including 180 deg +/- 1e-6 deg.
TEST(LambertTest, RoundTripAgainstKepler) {
  const double day = constants::kSecondsPerDay;
  for (double angle :
       {5.0, 60.0, 120.0, 179.9, 179.999999, 180.000001, 180.1, 240.0, 300.0, 355.0}) {
    for (double tof_days : {20.0, 100.0, 250.0, 400.0, 900.0}) {
      const Geometry g = AtAngle(angle);
      const LambertSolution s = SolveLambert(g.r1, g.r2, tof_days * day, kGmSun, TiltedPole());
      EXPECT_NEAR(s.transfer_angle, angle * kDegToRad, 1e-9) << angle;
      EXPECT_TRUE(RoundTrip(g.r1, g.r2, tof_days * day, kGmSun, s))
          << "angle " << angle << " deg, tof " << tof_days << " d, x " << s.x;
      // Motion is counter-clockwise about the pole.
      EXPECT_GT(g.r1.cross(s.v1).dot(TiltedPole()), 0.0);
    }
  }
}

// Exactly 180 deg: the normal fixes the plane; the solution is the limit of the neighbouring ones
// (the in-plane solution is regular at lambda = 0).
TEST(LambertTest, ExactlyOppositePositionsWithNormal) {
  const Vector3d r1(constants::kAuKm, 0, 0);
  const Vector3d r2(-1.52 * constants::kAuKm, 0, 0);
  const double tof = 250.0 * constants::kSecondsPerDay;
  const Vector3d pole = Vector3d(0.1, 0.0, 1.0);  // tilted: the plane is x-(z') with z' = pole_perp
  const LambertSolution s = SolveLambert(r1, r2, tof, kGmSun, pole);
  EXPECT_TRUE(RoundTrip(r1, r2, tof, kGmSun, s));
  // Angular momentum along the normal's part perpendicular to r1, i.e. +z.
  EXPECT_TRUE(CompareMatrices(r1.cross(s.v1).normalized(), Vector3d::UnitZ(), 1e-15));
  // Speeds continuous through 180 deg: at 180 -/+ 1e-7 rad (positions rotated in the x-y plane)
  // |v1| changes by O(1e-7) relative (a smooth function of the angle), so 1e-6.
  for (double eps : {-1e-7, 1e-7}) {
    const Vector3d r2b(-1.52 * constants::kAuKm * std::cos(eps),
                       -1.52 * constants::kAuKm * std::sin(eps), 0);
    const LambertSolution sb = SolveLambert(r1, r2b, tof, kGmSun, Vector3d::UnitZ());
    EXPECT_NEAR(sb.v1.norm(), s.v1.norm(), 1e-6 * s.v1.norm()) << eps;
    EXPECT_NEAR(sb.v2.norm(), s.v2.norm(), 1e-6 * s.v2.norm()) << eps;
  }
}

// The LambertWay overload: the two ways are different conics, both through r1 and r2, and the
// normal overload with the matching pole gives the same answer.
TEST(LambertTest, ShortAndLongWay) {
  const Geometry g = AtAngle(100.0);
  const double tof = 200.0 * constants::kSecondsPerDay;
  const LambertSolution s_short = SolveLambert(g.r1, g.r2, tof, kGmSun, LambertWay::kShort);
  const LambertSolution s_long = SolveLambert(g.r1, g.r2, tof, kGmSun, LambertWay::kLong);
  EXPECT_TRUE(RoundTrip(g.r1, g.r2, tof, kGmSun, s_short));
  EXPECT_TRUE(RoundTrip(g.r1, g.r2, tof, kGmSun, s_long));
  EXPECT_NEAR(s_short.transfer_angle, 100.0 * kDegToRad, 1e-12);
  EXPECT_NEAR(s_long.transfer_angle, 260.0 * kDegToRad, 1e-12);
  EXPECT_GT((s_short.v1 - s_long.v1).norm(), 1.0);  // km/s: genuinely different conics
  // Long way = retrograde about the pole = prograde about -pole.
  const LambertSolution s_neg = SolveLambert(g.r1, g.r2, tof, kGmSun, Vector3d(-TiltedPole()));
  EXPECT_TRUE(CompareMatrices(s_neg.v1, s_long.v1, 1e-12, Tolerance::kRelative));
}

// Hyperbolic, near-parabolic and Mars-centred cases (mu is an argument, not the Sun's).
TEST(LambertTest, HyperbolicAndMarsCentred) {
  const double mu = constants::kGmMars;
  const Vector3d r1(-570000.0, 8000.0, 100.0), r2(3000.0, 4000.0, 0.0);
  for (double tof_h : {10.0, 52.8, 200.0}) {
    const LambertSolution s = SolveLambert(r1, r2, tof_h * 3600.0, mu, Vector3d::UnitZ());
    // From the low end outward the map is well conditioned: 1e-9 relative always.
    EXPECT_TRUE(RoundTrip(r1, r2, tof_h * 3600.0, mu, s, /*backward=*/true))
        << tof_h << " h, x " << s.x;
    // Inward, the 10 h arc (e = 2.08, 16 km/s at 5000 km) amplifies a velocity rounding of 1e-15
    // at 570000 km to ~1e-5 km at r2 (|dr2/dv1| ~ 1e10 s here; the two propagators of
    // models/kepler.h disagree with each other by the same amount), so only the slower arcs are
    // checked forward. Energy and angular momentum of the solution are the same at both ends to
    // 1e-12 relative in every case (rounding of the reconstruction, eqs. 34 of Izzo 2015).
    if (tof_h > 10.0) {
      EXPECT_TRUE(RoundTrip(r1, r2, tof_h * 3600.0, mu, s)) << tof_h << " h";
    }
    const double e1 = s.v1.squaredNorm() / 2 - mu / r1.norm();
    const double e2 = s.v2.squaredNorm() / 2 - mu / r2.norm();
    EXPECT_NEAR(e1, e2, 1e-12 * std::abs(e1));
    EXPECT_TRUE(CompareMatrices(r1.cross(s.v1), r2.cross(s.v2), 1e-12, Tolerance::kRelative));
  }
  // The parabolic time of flight of the geometry gives x = 1 (Battin band) and still converges.
  const Vector3d a(7000.0, 0, 0), b(0, 9000.0, 0);
  const double c = (b - a).norm(), s = 0.5 * (a.norm() + b.norm() + c);
  const double lambda = std::sqrt(a.norm() * b.norm()) * std::cos(kPi / 4) / s;
  const double t_parabolic =
      2.0 * (1.0 - lambda * lambda * lambda) / 3.0 / std::sqrt(2.0 * kGmEarth / (s * s * s));
  const LambertSolution sp = SolveLambert(a, b, t_parabolic, kGmEarth, LambertWay::kShort);
  EXPECT_NEAR(sp.x, 1.0, 1e-10);
  EXPECT_TRUE(RoundTrip(a, b, t_parabolic, kGmEarth, sp));
  // Parabola: energy zero to the solver's accuracy (|v|^2/2 vs mu/r, 1e-9 relative).
  EXPECT_NEAR(0.5 * sp.v1.squaredNorm(), kGmEarth / a.norm(), 1e-9 * kGmEarth / a.norm());
}

TEST(LambertTest, RejectsDegenerateInput) {
  const Vector3d r1(7000, 0, 0);
  EXPECT_THROW(SolveLambert(r1, Vector3d(-8000, 0, 0), 3600, kGmEarth, LambertWay::kShort),
               std::invalid_argument);
  EXPECT_THROW(SolveLambert(r1, Vector3d(8000, 1, 0), -1.0, kGmEarth, LambertWay::kShort),
               std::invalid_argument);
  EXPECT_THROW(SolveLambert(r1, Vector3d(8000, 1, 0), 3600, 0.0, LambertWay::kShort),
               std::invalid_argument);
  EXPECT_THROW(SolveLambert(r1, Vector3d(-8000, 0, 0), 3600, kGmEarth, Vector3d::UnitX()),
               std::invalid_argument);
  EXPECT_THROW(SolveLambert(r1, Vector3d(8000, 0, 0), 3600, kGmEarth, Vector3d::UnitZ()),
               std::invalid_argument);
}

}  // namespace
}  // namespace lincov::transition
