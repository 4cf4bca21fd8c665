#include "models/star_horizon.h"

#include <gtest/gtest.h>

#include <cmath>

#include "models/constants.h"
#include "tests/test_util.h"

namespace lincov::models {
namespace {

namespace c = lincov::constants;
using lincov::testing::CentralDifferenceJacobian;
using lincov::testing::CompareMatrices;

// The sextant error of Table 1 (10 arcsec) and the Earth horizon (1 mile).
const double kSextant = 10.0 * c::kArcsecToRad;
const double kHorizonKm = 1.0 * c::kKmPerStatuteMile;

TEST(StarHorizonTest, CatalogueIsUnitAndWellSpread) {
  const auto& stars = NavigationStars();
  ASSERT_EQ(stars.size(), 24u);
  // Every direction of the sky within 50 deg of a star: sample a Fibonacci sphere.
  double worst = 0.0;
  constexpr int kDirections = 2000;
  for (int i = 0; i < kDirections; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / kDirections;
    const double phi = i * c::kPi * (3.0 - std::sqrt(5.0));
    const Vector3d u(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
    double best = c::kPi;
    for (const auto& s : stars)
      best = std::min(best, std::acos(std::clamp(s.u_gcrs.dot(u), -1.0, 1.0)));
    worst = std::max(worst, best);
  }
  for (const auto& s : stars) EXPECT_NEAR(s.u_gcrs.norm(), 1.0, 1e-15) << s.name;
  EXPECT_LT(worst * c::kRadToDeg, 50.0);
}

TEST(StarHorizonTest, ConstructedGeometry) {
  // Vehicle at rho on +x from the Earth's centre, star along +y: the body direction is -x, the
  // star 90 deg from it, the horizon on the +y side at gamma from -x: theta = 90 deg - gamma.
  const double rho = 100000.0;
  const Vector3d r(rho, 0, 0);
  const StarHorizonMeasurement m = MeasureStarHorizon(r, Vector3d::Zero(), c::kRadiusEarth,
                                                      Vector3d::UnitY(), kSextant, kHorizonKm);
  const double gamma = std::asin(c::kRadiusEarth / rho);
  EXPECT_NEAR(m.theta, 0.5 * c::kPi - gamma, 1e-15);
  EXPECT_NEAR(m.gamma, gamma, 1e-15);
  // Horizon error over the tangent distance sqrt(rho^2 - R^2).
  const double tangent = std::sqrt(rho * rho - c::kRadiusEarth * c::kRadiusEarth);
  EXPECT_NEAR(m.sigma, std::hypot(kSextant, kHorizonKm / tangent), 1e-18);
  // The limb point lies on the surface, on the +y side, and its radius is perpendicular to the
  // line of sight (tangency).
  EXPECT_NEAR(m.horizon_point.norm(), c::kRadiusEarth, 1e-8);
  EXPECT_GT(m.horizon_point.y(), 0.0);
  EXPECT_NEAR(m.horizon_point.dot(m.horizon_point - r), 0.0, 1e-3);
  // A position change along +y by dy turns the body direction by -dy/rho away from the star:
  // theta grows by dy/rho (first column of the analytic H along y).
  EXPECT_NEAR(m.H(1), 1.0 / rho, 1e-18);
  EXPECT_EQ(m.H.tail<3>().norm(), 0.0);
}

TEST(StarHorizonTest, JacobianMatchesCentralDifferences) {
  // A general geometry about the Moon; steps of 1 km: theta'' ~ 1/rho^2 ~ 1e-10 /km^2 gives a
  // truncation error ~1e-11 rad/km relative to |H| ~ 3e-5 rad/km; tolerance 1e-9 relative.
  const Vector3d r_moon(384000.0, 20000.0, -5000.0);
  const Vector3d r(350000.0, 40000.0, 10000.0);
  const Vector3d star = Vector3d(0.3, -0.8, 0.52).normalized();
  auto f = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd out(1);
    out(0) = MeasureStarHorizon(x.head<3>(), r_moon, c::kRadiusMoon, star, kSextant, 0.8).theta;
    return out;
  };
  Eigen::VectorXd x(6);
  x << r, Vector3d(0.1, 0.9, 0.0);
  const Eigen::MatrixXd fd = CentralDifferenceJacobian(f, x, Eigen::VectorXd::Constant(6, 1.0));
  const StarHorizonMeasurement m =
      MeasureStarHorizon(r, r_moon, c::kRadiusMoon, star, kSextant, 0.8);
  EXPECT_TRUE(CompareMatrices(m.H, fd, 1e-9, lincov::testing::Tolerance::kRelative));
}

TEST(StarHorizonTest, UsabilityRules) {
  const Vector3d r(100000.0, 0, 0);
  const StarHorizonMeasurement m = MeasureStarHorizon(r, Vector3d::Zero(), c::kRadiusEarth,
                                                      Vector3d::UnitY(), kSextant, kHorizonKm);
  const double lo = 10.0 * c::kDegToRad, hi = 120.0 * c::kDegToRad, sun = 20.0 * c::kDegToRad;
  // Sun along +y: limb (on +y) lit, but the star is at the Sun: refused.
  EXPECT_FALSE(
      SightingUsable(m, Vector3d::Zero(), Vector3d::UnitY(), Vector3d::UnitY(), lo, hi, sun));
  // Sun along +y tilted 45 deg towards +z: star 45 deg from the Sun, limb lit.
  const Vector3d u_sun = Vector3d(0, 1, 1).normalized();
  EXPECT_TRUE(SightingUsable(m, Vector3d::Zero(), Vector3d::UnitY(), u_sun, lo, hi, sun));
  // Sun along -y: the +y limb is dark.
  EXPECT_FALSE(SightingUsable(m, Vector3d::Zero(), Vector3d::UnitY(), -u_sun, lo, hi, sun));
  // Angle limits.
  EXPECT_FALSE(SightingUsable(m, Vector3d::Zero(), Vector3d::UnitY(), u_sun, lo, 0.5, sun));
}

TEST(StarHorizonTest, RefusesDegenerateGeometry) {
  EXPECT_THROW(MeasureStarHorizon(Vector3d(100, 0, 0), Vector3d::Zero(), c::kRadiusEarth,
                                  Vector3d::UnitY(), kSextant, kHorizonKm),
               std::domain_error);
  EXPECT_THROW(MeasureStarHorizon(Vector3d(1e5, 0, 0), Vector3d::Zero(), c::kRadiusEarth,
                                  -Vector3d::UnitX(), kSextant, kHorizonKm),
               std::domain_error);
}

}  // namespace
}  // namespace lincov::models
