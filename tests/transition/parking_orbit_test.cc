#include "transition/parking_orbit.h"

#include <gtest/gtest.h>

#include <cmath>

namespace lincov::transition {
namespace {

// A Moon state off every axis (km, km/s), so that no frame column is trivially exact.
models::BodyState MoonState() {
  models::BodyState moon;
  moon.r = Vector3d(-3.1e5, 2.2e5, 7.0e4);
  moon.v = Vector3d(-0.55, -0.78, -0.21);
  return moon;
}

TEST(ParkingOrbit, FrameIsTheMoonsOrbitalFrame) {
  // Orthonormal and right-handed to rounding (1e-15 on unit vectors); e1 along the Earth->Moon
  // line, h along r x v (a swapped column or sign fails by O(1)).
  const models::BodyState moon = MoonState();
  const Matrix3d f = MoonOrbitFrame(moon);
  EXPECT_LT((f.transpose() * f - Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(f.determinant(), 1.0, 1e-15);
  EXPECT_LT((f.col(0) - moon.r.normalized()).norm(), 1e-15);
  EXPECT_LT((f.col(2) - moon.r.cross(moon.v).normalized()).norm(), 1e-15);
  // The Moon's velocity lies in the (e1, e2) plane and points along +e2 (prograde).
  EXPECT_NEAR(f.col(2).dot(moon.v), 0.0, 1e-15);
  EXPECT_GT(f.col(1).dot(moon.v), 0.0);
}

TEST(ParkingOrbit, BurnIsTangentialOnTheCircle) {
  // |r| = R, |v| = speed, r . v = 0, both in the Moon's plane, theta measured from e1 towards
  // e2 (rounding of km-sized numbers: 1e-12 relative).
  const Matrix3d f = MoonOrbitFrame(MoonState());
  constexpr double kRadius = 1848.0, kSpeed = 2.5, kTheta = 2.1;
  const ParkingBurn b = BurnOnParkingOrbit(f, kRadius, kTheta, kSpeed);
  const Vector3d r = b.x.head<3>(), v = b.x.tail<3>();
  EXPECT_NEAR(r.norm(), kRadius, 1e-12 * kRadius);
  EXPECT_NEAR(v.norm(), kSpeed, 1e-12 * kSpeed);
  EXPECT_NEAR(r.dot(v), 0.0, 1e-12 * kRadius * kSpeed);
  EXPECT_NEAR(r.dot(f.col(2)), 0.0, 1e-12 * kRadius);
  EXPECT_NEAR(std::atan2(r.dot(f.col(1)), r.dot(f.col(0))), kTheta, 1e-12);
  EXPECT_GT(r.cross(v).dot(f.col(2)), 0.0);  // the parking orbit turns the Moon's way
}

TEST(ParkingOrbit, DerivativesMatchCentralDifferences) {
  // Central differences with steps 1e-6 (rad, km/s): truncation ~ h^2 / 6 ~ 2e-13 relative,
  // rounding ~ 1e-16 x 1848 km / 1e-6 ~ 2e-7 km on derivatives of ~1848 km/rad: 1e-9 relative
  // bounds both; a wrong sign or a swapped radial/along is O(1).
  const Matrix3d f = MoonOrbitFrame(MoonState());
  constexpr double kRadius = 1848.0, kSpeed = 2.5, kTheta = -0.7, kH = 1e-6;
  const ParkingBurn b = BurnOnParkingOrbit(f, kRadius, kTheta, kSpeed);
  const Vector6d d_theta = (BurnOnParkingOrbit(f, kRadius, kTheta + kH, kSpeed).x -
                            BurnOnParkingOrbit(f, kRadius, kTheta - kH, kSpeed).x) /
                           (2.0 * kH);
  const Vector6d d_speed = (BurnOnParkingOrbit(f, kRadius, kTheta, kSpeed + kH).x -
                            BurnOnParkingOrbit(f, kRadius, kTheta, kSpeed - kH).x) /
                           (2.0 * kH);
  EXPECT_LT((b.d_theta - d_theta).norm(), 1e-9 * d_theta.norm());
  EXPECT_LT((b.d_speed - d_speed).norm(), 1e-9 * d_speed.norm());
}

}  // namespace
}  // namespace lincov::transition
