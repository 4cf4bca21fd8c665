#include "models/observation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "models/constants.h"
#include "tests/test_util.h"

namespace lincov::models {
namespace {

using constants::kArcsecToRad;
using constants::kDegToRad;
using constants::kPi;
using constants::kRadiusEarth;
using constants::kRadiusMoon;
using lincov::testing::CentralDifferenceJacobian;
using lincov::testing::CompareMatrices;
using lincov::testing::Tolerance;

struct Geometry {
  const char* name;
  Vector3d r;       // vehicle, km, GCRS
  Vector3d r_body;  // body centre, km, GCRS
  double radius;    // km
};

// Oracle: central differences of z(x) (through MeasurementResidual, so the right-ascension wrap
// at 0 / 2 pi does not enter). Step: h = 1e-5 L per component, L = min(rho - R, rho cos(delta)),
// the shortest length over which z changes by O(1) relative (the subtense near the body's surface,
// the right ascension near a pole). Truncation error is O((h/L)^2) = 1e-10 relative, round-off
// O(eps rho / h). Measured: <= 3e-10 relative to each row's largest entry, and 8e-9 for the
// subtense and declination rows at dec 89.9 deg, where h = 1e-5 rho cos(delta) = 3.5 m is tiny
// against rho and round-off dominates. Tolerance 1e-7 relative per row: ten times the worst,
// and far below any real error in H (a wrong sign or factor changes a row by O(1)).
TEST(Observation, JacobianMatchesCentralDifferences) {
  const Vector3d r_moon(-300000.0, 200000.0, 100000.0);
  const Geometry cases[] = {
      {"Earth from mid-course", {150000.0, -80000.0, 40000.0}, Vector3d::Zero(), kRadiusEarth},
      {"Moon from 11000 km", {-290000.0, 195000.0, 102000.0}, r_moon, kRadiusMoon},
      {"Earth from low altitude", {7000.0, 100.0, -300.0}, Vector3d::Zero(), kRadiusEarth},
      {"Earth near the north pole of the sky (dec 89.9 deg)",
       -200000.0 * Vector3d(std::cos(89.9 * kDegToRad) * std::cos(0.3),
                            std::cos(89.9 * kDegToRad) * std::sin(0.3), std::sin(89.9 * kDegToRad)),
       Vector3d::Zero(), kRadiusEarth},
      {"Earth just below RA 2 pi (across the wrap)",
       {-1.0e5, 1.0e-3, -2.0e4},
       Vector3d::Zero(),
       kRadiusEarth},
  };
  for (const Geometry& g : cases) {
    SCOPED_TRACE(g.name);
    Vector6d x0;
    x0 << g.r, Vector3d(1.1, -0.4, 0.2);
    const AngleMeasurement m0 = ObserveBody(g.r, g.r_body, g.radius);
    const Vector3d d = g.r_body - g.r;
    const double length = std::min(d.norm() - g.radius, d.head<2>().norm());
    const auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      return MeasurementResidual(ObserveBody(x.head<3>(), g.r_body, g.radius).z, m0.z);
    };
    const Eigen::MatrixXd H_fd =
        CentralDifferenceJacobian(f, x0, Eigen::VectorXd::Constant(6, 1e-5 * length));
    for (int row = 0; row < 3; ++row) {
      SCOPED_TRACE(row);
      EXPECT_TRUE(CompareMatrices(m0.H.row(row), H_fd.row(row), 1e-7, Tolerance::kRelative));
    }
    // The body position is given: z does not depend on the vehicle velocity at all.
    EXPECT_TRUE(m0.H.rightCols<3>().isZero(0.0));
  }
}

// Oracle: App. B, sigma = sqrt(100 + (0.001 gamma)^2) arcsec; for gamma = 6578 arcsec by hand
// sqrt(100 + 6.578^2) = 11.969548195316312 arcsec. Tolerance 1e-14 relative: only the
// arcsec <-> rad conversion and a hypot, a few ulps.
TEST(Observation, SigmaFormulaMatchesHandValues) {
  const double sigma = ObservationSigmaRad(6578.0 * kArcsecToRad);
  EXPECT_NEAR(sigma / kArcsecToRad, 11.969548195316312, 1e-14 * 12.0);
  // gamma = 0: the floor alone.
  EXPECT_NEAR(ObservationSigmaRad(0.0) / kArcsecToRad, 10.0, 1e-14 * 10.0);
  // Parameters are honoured: base 5, coefficient 0.002 at gamma = 6578": sqrt(25 + 13.156^2).
  const ObservationNoise noise{5.0, 0.002};
  EXPECT_NEAR(ObservationSigmaRad(6578.0 * kArcsecToRad, noise) / kArcsecToRad, 14.074101605431162,
              1e-14 * 15.0);
  EXPECT_THROW(ObservationSigmaRad(-1e-3), std::invalid_argument);
  EXPECT_THROW(ObservationSigmaRad(1e-3, ObservationNoise{-1.0, 0.001}), std::invalid_argument);
}

// Oracle: the Earth seen from 200,000 km (the seed's example): gamma = asin(6378.137/200000)
// = 0.03189609303042124 rad = 6579.041 arcsec, sigma = 11.970120566941803 arcsec (evaluated
// independently in Python). Q = sigma^2 I. Tolerances: 1e-13 relative (asin and conversions).
TEST(Observation, EarthFrom200000KmHasSeedSigma) {
  const Vector3d r = 200000.0 * Vector3d(0.6, -0.8, 0.0);
  const AngleMeasurement m = ObserveBody(r, Vector3d::Zero(), kRadiusEarth);
  EXPECT_NEAR(m.gamma_rad, 0.03189609303042124, 1e-13 * 0.032);
  EXPECT_NEAR(m.z(0), 2.0 * 0.03189609303042124, 1e-13 * 0.064);
  const double sigma = 11.970120566941803 * kArcsecToRad;
  EXPECT_TRUE(
      CompareMatrices(m.Q, sigma * sigma * Matrix3d::Identity(), 1e-13, Tolerance::kRelative));
}

// Oracle: 2 asin(6378.137 / 384400) = 1.9014417352900215 deg (Python); "about 1.9 deg".
// Tolerance 1e-12 deg: asin round-off.
TEST(Observation, EarthSubtenseFromLunarDistance) {
  const Vector3d r(0.0, 384400.0, 0.0);
  const AngleMeasurement m = ObserveBody(r, Vector3d::Zero(), kRadiusEarth);
  EXPECT_NEAR(m.z(0) / kDegToRad, 1.9014417352900215, 1e-12);
  EXPECT_NEAR(HalfSubtense(r, Vector3d::Zero(), kRadiusEarth), m.gamma_rad, 0.0);
}

// Oracle: right ascension / declination of simple directions by inspection. Tolerance 1e-14 rad:
// atan2 is correctly rounded to an ulp or two; the (1, 1, sqrt 2) vector carries one rounding of
// sqrt 2.
TEST(Observation, RightAscensionAndDeclinationOfAxes) {
  struct Case {
    Vector3d direction;  // vehicle -> body
    double ra_deg, dec_deg;
  };
  const Case cases[] = {
      {{1.0, 0.0, 0.0}, 0.0, 0.0},
      {{0.0, 1.0, 0.0}, 90.0, 0.0},
      {{-1.0, 0.0, 0.0}, 180.0, 0.0},
      {{0.0, -1.0, 0.0}, 270.0, 0.0},
      {{1.0, 1.0, std::sqrt(2.0)}, 45.0, 45.0},
      {{1.0, -1.0, -std::sqrt(2.0)}, 315.0, -45.0},
      {{-1.0, -1.0, 0.0}, 225.0, 0.0},
  };
  const Vector3d r_moon(384400.0, 0.0, 0.0);
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message() << c.direction.transpose());
    // Moon observed from a vehicle placed so that the Moon lies along `direction`.
    const Vector3d r = r_moon - 50000.0 * c.direction.normalized();
    const AngleMeasurement m = ObserveBody(r, r_moon, kRadiusMoon);
    EXPECT_NEAR(m.z(1), c.ra_deg * kDegToRad, 1e-14);
    EXPECT_NEAR(m.z(2), c.dec_deg * kDegToRad, 1e-14);
    // Earth observed along the same direction (Earth at the origin).
    const AngleMeasurement e =
        ObserveBody(-60000.0 * c.direction.normalized(), Vector3d::Zero(), kRadiusEarth);
    EXPECT_NEAR(e.z(1), c.ra_deg * kDegToRad, 1e-14);
    EXPECT_NEAR(e.z(2), c.dec_deg * kDegToRad, 1e-14);
  }
}

// The documented range is [0, 2 pi): a direction a hair below the +X axis (atan2 = -1e-17,
// which plus 2 pi rounds to 2 pi) must come out in range, next to 0 or 2 pi.
TEST(Observation, RightAscensionStaysInHalfOpenRange) {
  const AngleMeasurement m =
      ObserveBody(Vector3d(-1.0e5, 1.0e-12, 0.0), Vector3d::Zero(), kRadiusEarth);
  EXPECT_GE(m.z(1), 0.0);
  EXPECT_LT(m.z(1), 2.0 * kPi);
  Vector3d zero_ra = m.z;
  zero_ra(1) = 0.0;
  EXPECT_NEAR(MeasurementResidual(m.z, zero_ra)(1), 0.0, 1e-15);
}

// Oracle: by hand. RA 0.01 minus RA 2 pi - 0.01 is +0.02 across the wrap, and the reverse -0.02.
TEST(Observation, ResidualWrapsRightAscension) {
  const Vector3d a(0.1, 0.01, 0.3), b(0.05, 2.0 * kPi - 0.01, -0.2);
  const Vector3d ab = MeasurementResidual(a, b), ba = MeasurementResidual(b, a);
  EXPECT_NEAR(ab(0), 0.05, 1e-15);
  EXPECT_NEAR(ab(1), 0.02, 1e-14);
  EXPECT_NEAR(ab(2), 0.5, 1e-15);
  EXPECT_NEAR(ba(1), -0.02, 1e-14);
}

TEST(Observation, ThrowsAtPoleAndInsideBody) {
  // Body centre straight above / below the vehicle: declination +-90 deg.
  EXPECT_THROW(ObserveBody(Vector3d(0.0, 0.0, -1.0e5), Vector3d::Zero(), kRadiusEarth),
               std::domain_error);
  EXPECT_THROW(ObserveBody(Vector3d(0.0, 0.0, 1.0e5), Vector3d::Zero(), kRadiusEarth),
               std::domain_error);
  // Inside the body, and on the surface.
  EXPECT_THROW(ObserveBody(Vector3d(1000.0, 0.0, 0.0), Vector3d::Zero(), kRadiusEarth),
               std::domain_error);
  EXPECT_THROW(HalfSubtense(Vector3d(kRadiusEarth, 0.0, 0.0), Vector3d::Zero(), kRadiusEarth),
               std::domain_error);
  EXPECT_THROW(ObserveBody(Vector3d(1.0e5, 0.0, 0.0), Vector3d::Zero(), 0.0),
               std::invalid_argument);
}

// Oracle: on the Earth-Moon line the two bodies subtend equal angles where
// R_E / d_E = R_M / d_M with d_E + d_M = 384400 km, i.e. d_M = 384400 R_M / (R_E + R_M)
// = 82293.6 km (by hand). 300 km either side decides the choice.
TEST(Observation, LargerPicksMoonWhenCloseToIt) {
  const Vector3d r_moon(384400.0, 0.0, 0.0);
  const Vector3d near_moon(384400.0 - 82000.0, 0.0, 0.0);
  const Vector3d farther(384400.0 - 82600.0, 0.0, 0.0);
  EXPECT_EQ(ResolveBody(BodyChoice::kLarger, near_moon, r_moon), BodyChoice::kMoon);
  EXPECT_EQ(ResolveBody(BodyChoice::kLarger, farther, r_moon), BodyChoice::kEarth);
  EXPECT_EQ(ResolveBody(BodyChoice::kLarger, Vector3d(1.0e5, 2.0e4, 0.0), r_moon),
            BodyChoice::kEarth);
  EXPECT_EQ(ResolveBody(BodyChoice::kLarger, Vector3d(370000.0, 5000.0, 0.0), r_moon),
            BodyChoice::kMoon);
  // Fixed choices are passed through whatever the geometry.
  EXPECT_EQ(ResolveBody(BodyChoice::kEarth, near_moon, r_moon), BodyChoice::kEarth);
  EXPECT_EQ(ResolveBody(BodyChoice::kMoon, Vector3d(1.0e5, 2.0e4, 0.0), r_moon), BodyChoice::kMoon);

  // ObserveChosenBody observes the resolved body: the Moon 82000 km away, along +X.
  const AngleMeasurement m = ObserveChosenBody(BodyChoice::kLarger, near_moon, r_moon);
  EXPECT_NEAR(m.gamma_rad, std::asin(kRadiusMoon / 82000.0), 1e-15);
  EXPECT_NEAR(m.z(1), 0.0, 1e-15);
  const AngleMeasurement e = ObserveChosenBody(BodyChoice::kEarth, near_moon, r_moon);
  EXPECT_NEAR(e.gamma_rad, std::asin(kRadiusEarth / (384400.0 - 82000.0)), 1e-15);
  EXPECT_NEAR(e.z(1), kPi, 1e-15);
}

}  // namespace
}  // namespace lincov::models
