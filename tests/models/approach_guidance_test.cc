#include "models/approach_guidance.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <utility>

#include "models/constants.h"
#include "models/kepler.h"
#include "tests/test_util.h"

namespace lincov::models {
namespace {

using constants::kArcsecToRad;
using constants::kDegToRad;
using constants::kGmMars;
using constants::kPi;

// An approach state about 1 day before periapsis on a hyperbola like the seed's (r_p 4388 km,
// V_inf ~ 2.9 km/s), built from perifocal formulas (test data, independent of the code tested),
// tilted so that no component vanishes.
Vector6d ApproachState(double nu_deg) {
  const double rp = 4388.0, vinf = 2.9;
  const double e = 1.0 + rp * vinf * vinf / kGmMars;
  const double p = rp * (1.0 + e), nu = nu_deg * kDegToRad;
  const double r = p / (1.0 + e * std::cos(nu));
  const Vector3d r_pf(r * std::cos(nu), r * std::sin(nu), 0.0);
  const Vector3d v_pf = std::sqrt(kGmMars / p) * Vector3d(-std::sin(nu), e + std::cos(nu), 0.0);
  const Matrix3d rot = Eigen::AngleAxisd(0.3, Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  Vector6d x;
  x << rot * r_pf, rot * v_pf;
  return x;
}

// Eq. (3) against a direct two-body solve: the impulse along u(lambda) that gives the periapsis
// radius r_p_target, found by bracketing the root of r_p(dv) - r_p_target with TOMS 748 on the
// osculating conic of models/kepler.h (no shared code with eq. (3)). Both roots of eq. (3) are
// checked to reach the target, and the lesser to be the root nearest zero. Tolerance 1e-9
// relative (issue 9): eq. (3) is closed form (rounding ~1e-13 relative on these magnitudes,
// amplified by at most the conditioning r^2/(r^2 - r_p^2) ~ 1) and the bracket is closed to
// 1e-13 of the root.
TEST(ApproachGuidanceTest, Eq3MatchesDirectPeriapsisSolve) {
  for (double nu : {-140.0, -120.0, -90.0}) {
    const Vector6d x = ApproachState(nu);
    const double rp_now = PerigeeRadius(x, kGmMars);
    for (double lambda_deg : {90.0, 60.0, 120.0, 0.0, 180.0}) {
      for (double target : {rp_now - 150.0, rp_now + 40.0, rp_now + 300.0}) {
        const double lambda = lambda_deg * kDegToRad;
        const Vector3d u = ImpulseDirection(x, lambda);
        auto rp_of = [&](double dv) {
          Vector6d y = x;
          y.tail<3>() += dv * u;
          return PerigeeRadius(y, kGmMars) - target;
        };
        const ApproachDeltaV eq3 = ApproachDeltaVEq3(x, lambda, target, kGmMars);
        ASSERT_TRUE(eq3.real) << nu << " " << lambda_deg << " " << target;
        for (double root : {eq3.plus, eq3.minus}) {
          EXPECT_NEAR(rp_of(root) + target, target, 1e-9 * target)
              << "nu " << nu << " lambda " << lambda_deg << " root " << root;
        }
        // Direct solve: expand a bracket from 0 towards the lesser root's side.
        const double step = 1e-4 * (eq3.lesser >= 0 ? 1.0 : -1.0);
        double a = 0.0, b = step;
        while (rp_of(a) * rp_of(b) > 0.0 && std::abs(b) < 10.0) {
          a = b;
          b *= 2.0;
        }
        std::uintmax_t iters = 200;
        const auto bracket = boost::math::tools::toms748_solve(
            rp_of, std::min(a, b), std::max(a, b),
            [](double l, double h) { return std::abs(h - l) <= 1e-13 * std::abs(h); }, iters);
        const double direct = 0.5 * (bracket.first + bracket.second);
        EXPECT_NEAR(eq3.lesser, direct, 1e-9 * std::abs(direct))
            << "nu " << nu << " lambda " << lambda_deg << " target " << target;
      }
    }
  }
}

// At the nominal periapsis the lesser root is zero, and u(90 deg) raises the periapsis.
TEST(ApproachGuidanceTest, Eq3ZeroAtNominalAndDirectionSense) {
  const Vector6d x = ApproachState(-120.0);
  const double rp = PerigeeRadius(x, kGmMars);
  EXPECT_NEAR(ApproachDeltaVEq3(x, 90 * kDegToRad, rp, kGmMars).lesser, 0.0, 1e-12);
  Vector6d y = x;
  y.tail<3>() += 1e-3 * ImpulseDirection(x, 90 * kDegToRad);
  EXPECT_GT(PerigeeRadius(y, kGmMars), rp);
  EXPECT_GT(ApproachDeltaVEq3(x, 90 * kDegToRad, rp + 10.0, kGmMars).lesser, 0.0);
}

// Eq. (5) is the first-order error of the figure 5 relation D(theta_a, r_a): its partials by
// central differences (step 1e-6 rad, 1e-3 km: truncation ~1e-12 relative) give the same sigma,
// and eq. (7): sigma_D = r sigma_theta exactly at theta_n = 90 deg.
TEST(ApproachGuidanceTest, SigmaDeviationEq5AndEq7) {
  const double r = 570000.0, sigma_theta = 10 * kArcsecToRad;
  const double sigma_r = SigmaRangeSubtended(r, 3388.0, 5.0, 10 * kArcsecToRad);
  EXPECT_DOUBLE_EQ(SigmaDeviation(kPi / 2, r, sigma_r, sigma_theta), r * sigma_theta);
  for (double theta_deg : {85.0, 90.0, 60.0, 120.0}) {
    const double th = theta_deg * kDegToRad;
    const double d_dtheta =
        (DeviationFromAngle(th + 1e-6, r, th, r) - DeviationFromAngle(th - 1e-6, r, th, r)) / 2e-6;
    const double d_dr =
        (DeviationFromAngle(th, r + 1e-3, th, r) - DeviationFromAngle(th, r - 1e-3, th, r)) / 2e-3;
    const double expected = std::hypot(d_dtheta * sigma_theta, d_dr * sigma_r);
    EXPECT_NEAR(SigmaDeviation(th, r, sigma_r, sigma_theta), expected, 1e-6 * expected)
        << theta_deg;
  }
  // Subtended-angle range error against the derivative of r = R / sin(alpha) (step 1e-9 rad on
  // alpha ~ 6e-3 rad, 1e-4 km on R; 1e-6 relative covers truncation and rounding).
  const double big_r = 3388.0, alpha = std::asin(big_r / r);
  const double dr_dalpha = (big_r / std::sin(alpha + 1e-9) - big_r / std::sin(alpha - 1e-9)) / 2e-9;
  const double dr_dR = 1.0 / std::sin(alpha);
  const double s_fd = std::hypot(dr_dR * 5.0, dr_dalpha * 10 * kArcsecToRad);
  // The seed's formula is the small-angle form (sin alpha ~ alpha, cos alpha ~ 1): agreement to
  // alpha^2 ~ 4e-5 relative at 570000 km.
  EXPECT_NEAR(SigmaRangeSubtended(r, big_r, 5.0, 10 * kArcsecToRad), s_fd, 1e-4 * s_fd);
}

// Eq. (4) and the figure 5 relation are the same thing for a fixed star direction: random
// positions, 1e-9 relative (cancellation of two ~1e5 km terms to a ~1e3 km D).
TEST(ApproachGuidanceTest, Figure5RelationEqualsEq4) {
  const Vector6d xn = ApproachState(-120.0);
  const Vector3d rn = xn.head<3>();
  for (double delta_n : {0.0, 10.0, 54.73, 90.0}) {
    for (double theta_n : {80.0, 90.0, 100.0}) {
      const Vector3d l = DeviationDirection(xn, theta_n * kDegToRad, delta_n * kDegToRad);
      EXPECT_NEAR(l.norm(), 1.0, 1e-15);
      EXPECT_NEAR(StarToBodyAngle(l, rn), theta_n * kDegToRad, 1e-14);
      const Vector3d ra = rn + Vector3d(700.0, -1500.0, 400.0);
      const double d4 = DeviationFromPositions(l, ra, rn);
      const double d5 =
          DeviationFromAngle(StarToBodyAngle(l, ra), ra.norm(), StarToBodyAngle(l, rn), rn.norm());
      EXPECT_NEAR(d4, d5, 1e-9 * rn.norm()) << theta_n << " " << delta_n;
    }
  }
  // theta_n = 90, delta_n = 0 is the in-plane direction of motion perpendicular to r.
  const Vector3d l = DeviationDirection(xn, kPi / 2, 0.0);
  EXPECT_NEAR(l.dot(rn), 0.0, 1e-9 * rn.norm());
  EXPECT_GT(l.dot(xn.tail<3>()), 0.0);
}

// Substitute star: exact when everything is in one plane with r_n; the rotation about r_n keeps
// theta_n and lands in the star's plane.
TEST(ApproachGuidanceTest, SubstituteStar) {
  const Vector6d xn = ApproachState(-120.0);
  const Vector3d rn = xn.head<3>();
  const Vector3d l = DeviationDirection(xn, kPi / 2, 0.0);
  const Vector3d star = DeviationDirection(xn, 70.0 * kDegToRad, 0.0);  // same plane as r_n, l
  const Vector3d ra = rn + 900.0 * l - 500.0 * rn.normalized();         // in that plane too
  const double theta_a = SubstituteStarAngle(StarToBodyAngle(star, ra), StarToBodyAngle(star, rn),
                                             StarToBodyAngle(l, rn));
  EXPECT_NEAR(theta_a, StarToBodyAngle(l, ra), 1e-13);
  // Star out of the plane: rotate the desired direction into its plane.
  const Vector3d star2 = DeviationDirection(xn, 65.0 * kDegToRad, 30.0 * kDegToRad);
  const Vector3d l2 = RotateIntoStarPlane(rn, l, star2);
  EXPECT_NEAR(StarToBodyAngle(l2, rn), kPi / 2, 1e-14);
  EXPECT_NEAR(l2.dot(rn.cross(star2)), 0.0, 1e-14);
  EXPECT_GT(l2.dot(star2), 0.0);
}

// Eqs. (1)-(2) are the first-order errors of the sine law r_e = sin(A+B)/sin(A) r_em =
// sin(C)/sin(A) r_em: central differences (step 1e-7 rad: truncation ~1e-12 relative).
TEST(ApproachGuidanceTest, RangeDeterminationEqs1And2) {
  const double r_e = 1460000.0, r_em = 384400.0, s = 20 * kArcsecToRad, sa = 10 * kArcsecToRad;
  for (double b_deg : {40.0, 90.0, 122.0, 160.0}) {
    const double b = b_deg * kDegToRad;
    const RangeTriangle t = SolveRangeTriangle(r_e, r_em, b);
    // Sine law holds: r_e / sin C = r_em / sin A = r_m / sin B.
    EXPECT_NEAR(r_e / std::sin(t.c), r_em / std::sin(t.a), 1e-9 * r_e / std::sin(t.c));
    EXPECT_NEAR(t.r_b / std::sin(b), r_em / std::sin(t.a), 1e-9 * t.r_b / std::sin(b));
    const double h = 1e-7;
    auto re_ab = [&](double a, double bb) { return std::sin(a + bb) / std::sin(a) * r_em; };
    auto re_ac = [&](double a, double c) { return std::sin(c) / std::sin(a) * r_em; };
    const double da = (re_ab(t.a + h, b) - re_ab(t.a - h, b)) / (2 * h);
    const double db = (re_ab(t.a, b + h) - re_ab(t.a, b - h)) / (2 * h);
    const double expected1 = std::hypot(da * sa, db * s);
    EXPECT_NEAR(RangeSigmaMeasuringB(t.a, b, t.r_b, r_em, sa, s), expected1, 1e-6 * expected1);
    const double da2 = (re_ac(t.a + h, t.c) - re_ac(t.a - h, t.c)) / (2 * h);
    const double dc2 = (re_ac(t.a, t.c + h) - re_ac(t.a, t.c - h)) / (2 * h);
    const double expected2 = std::hypot(da2 * sa, dc2 * s);
    EXPECT_NEAR(RangeSigmaMeasuringC(t.a, t.c, r_e, sa, s), expected2, 1e-6 * expected2);
  }
}

// Appendix: Delta V_pc is the chord of the rotated velocity, beta its angle to V1; the node
// formula is the derivative of Lambda_N = Lambda_inf - asin(tan xi cot i) (central difference).
TEST(ApproachGuidanceTest, PlaneChangeAndNodeShift) {
  const Vector3d v1(2.0, 2.5, 0.3);
  for (double phi_deg : {0.01, 0.5, 5.0, 30.0}) {
    const double phi = phi_deg * kDegToRad;
    const Vector3d v2 = Eigen::AngleAxisd(phi, v1.cross(Vector3d::UnitZ()).normalized()) * v1;
    const PlaneChange pc = PlaneChangeDeltaV(v1.norm(), phi);
    EXPECT_NEAR(pc.dv, (v2 - v1).norm(), 1e-14 * v1.norm());
    // beta is the angle between Delta V_pc and V2 (see the header); atan2 form, rounding ~1e-15.
    const Vector3d dv = v2 - v1;
    const double beta = std::atan2(dv.cross(v2).norm(), dv.dot(v2));
    EXPECT_NEAR(pc.beta, beta, 1e-12);
  }
  const double xi = 20 * kDegToRad, inc = 55 * kDegToRad, h = 1e-6;
  auto node = [&](double i) { return -std::asin(std::tan(xi) / std::tan(i)); };
  const double fd = (node(inc + h) - node(inc - h)) / (2 * h);
  EXPECT_NEAR(NodeShiftPerInclination(inc, xi), fd, 1e-8);
  // Inclination and node of a known plane.
  Vector6d x;
  x << 7000, 0, 0, 0, 5.0 * std::cos(0.4), 5.0 * std::sin(0.4);
  EXPECT_NEAR(Inclination(x), 0.4, 1e-15);
  EXPECT_NEAR(NodeLongitude(x), 0.0, 1e-15);
}

// Flight-path angle: negative approaching, -90 deg on a radial fall.
TEST(ApproachGuidanceTest, FlightPathAngle) {
  const Vector6d x = ApproachState(-120.0);
  EXPECT_LT(FlightPathAngle(x), 0.0);
  EXPECT_NEAR(std::sin(FlightPathAngle(x)), x.head<3>().normalized().dot(x.tail<3>().normalized()),
              1e-15);
  Vector6d radial;
  radial << 1e5, 0, 0, -3, 0, 0;
  EXPECT_NEAR(FlightPathAngle(radial), -kPi / 2, 1e-15);
}

}  // namespace
}  // namespace lincov::models
