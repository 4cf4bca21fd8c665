#include "transition/site_crossing.h"

#include <gtest/gtest.h>

#include <cmath>

#include "models/constants.h"
#include "models/landing.h"
#include "models/time_scales.h"

namespace lincov::transition {
namespace {

namespace c = lincov::constants;

Vector3d RotateAbout(const Vector3d& v, const Vector3d& k, double a) {
  return v * std::cos(a) + k.cross(v) * std::sin(a) + k * k.dot(v) * (1.0 - std::cos(a));
}

TEST(SiteCrossingTest, SignedPlaneAngleFollowsTheNormal) {
  const Vector3d x = Vector3d::UnitX(), y = Vector3d::UnitY(), z = Vector3d::UnitZ();
  EXPECT_NEAR(SignedPlaneAngle(x, y, z), 0.5 * c::kPi, 1e-15);
  EXPECT_NEAR(SignedPlaneAngle(x, y, -z), -0.5 * c::kPi, 1e-15);
}

// A plane built so that the site lies in it at offset 0 with entry range angle phi0: the scan
// must find that offset (to its linear interpolation over a 0.05 h step: the site's distance from
// the plane is smooth on the scale of hours, so the root is good to ~1e-4 h) and phi0.
TEST(SiteCrossingTest, FindsAConstructedCrossing) {
  const double t0 = models::UtcIsoToTdbSeconds("1969-07-24T16:33:00");
  const models::EarthRotation earth(t0);
  const models::LandingSite site =
      models::LandingSite::FromGeodetic(13.3 * c::kDegToRad, -169.15 * c::kDegToRad);
  constexpr double kPhi0 = 0.44;
  const Vector3d u_l = earth.SiteUnitGcrs(site, t0 + models::FlightTimeFromEntry(kPhi0));
  // A normal perpendicular to u_l, inclined to the pole; the entry point kPhi0 before the site.
  const Vector3d n = u_l.cross(Vector3d(0.3, -0.5, 0.8)).normalized();
  const Vector3d u_e = RotateAbout(u_l, n, -kPhi0);
  constexpr double kCurrentOffsetH = 5.0;
  const auto crossing =
      ScanSiteCrossing(earth, site, t0, u_e, n, 3.0, kPhi0 + 0.05, kCurrentOffsetH);
  ASSERT_TRUE(crossing.has_value());
  EXPECT_NEAR(crossing->epoch_offset_h, kCurrentOffsetH, 1e-3);
  // phi at the scan point next to the root: within one step's Earth rotation (0.05 h x 15 deg/h
  // = 0.013 rad) of phi0.
  EXPECT_NEAR(crossing->phi_rad, kPhi0, 0.015);
}

TEST(SiteCrossingTest, NoCrossingInAShortWindow) {
  const double t0 = models::UtcIsoToTdbSeconds("1969-07-24T16:33:00");
  const models::EarthRotation earth(t0);
  const models::LandingSite site =
      models::LandingSite::FromGeodetic(13.3 * c::kDegToRad, -169.15 * c::kDegToRad);
  // The site 90 deg out of the plane stays far from it over 0.2 h.
  const Vector3d u_l = earth.SiteUnitGcrs(site, t0);
  const Vector3d n = u_l;
  const Vector3d u_e = u_l.cross(Vector3d::UnitZ()).normalized();
  EXPECT_FALSE(ScanSiteCrossing(earth, site, t0, u_e, n, 0.1, 0.4, 0.0).has_value());
}

}  // namespace
}  // namespace lincov::transition
