#include "models/circumlunar_guidance.h"
#include "tests/models/two_body_guidance.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "models/constants.h"
#include "models/kepler.h"
#include "transition/lambert.h"

namespace lincov::models {
namespace {

namespace c = lincov::constants;

using testing::TwoBody;

// A selenocentric hyperbola with perilune radius rp, speed at infinity vinf, inclined plane;
// returned `dt` seconds before perilune.
Vector6d LunarHyperbola(double rp, double vinf, double dt) {
  const double vp = std::sqrt(vinf * vinf + 2.0 * c::kGmMoon / rp);
  const Vector3d n = Vector3d(0.2, -0.3, 1.0).normalized();
  const Vector3d u = n.cross(Vector3d::UnitX()).normalized();
  Vector6d xp;
  xp.head<3>() = rp * u;
  xp.tail<3>() = vp * n.cross(u);
  return PropagateKepler(xp, -dt, c::kGmMoon);
}

TEST(CircumlunarGuidance, PericentreVectorMatchesEccentricityVector) {
  // Oracle: r_p e_vec / e from OsculatingConic (a different formula). 1e-9 relative is ~1e4 eps,
  // the conditioning of the true anomaly from cos phi near pericentre.
  for (double dt : {-7200.0, -600.0, 3600.0}) {
    const Vector6d x = LunarHyperbola(1887.4, 1.0, -dt);
    const OsculatingConic k = OsculatingConic::FromState(x, c::kGmMoon);
    const Vector3d expected = k.rp * k.e_vec.normalized();
    EXPECT_LT((PericentreVector(x, c::kGmMoon) - expected).norm(), 1e-9 * k.rp) << dt;
  }
}

TEST(CircumlunarGuidance, RotateIntoPlaneKeepsAngleAndRadius) {
  const Vector3d r0(30000.0, 10000.0, 5000.0);
  const Vector3d eta = Vector3d(0.1, -0.2, 1.0).normalized();
  for (double th : {0.7, 2.5, 4.0}) {
    const CentralAngle a{std::cos(th), std::sin(th)};
    const Vector3d r = RotateIntoPlane(r0, a, eta, 2000.0);
    // Exact geometry to rounding (1e-12 relative).
    EXPECT_NEAR(r.norm(), 2000.0, 1e-9);
    EXPECT_NEAR(r.dot(eta), 0.0, 1e-9);
    EXPECT_NEAR(r.normalized().dot(r0.normalized()), std::cos(th), 1e-12);
    EXPECT_GT(r0.cross(r).dot(eta) * std::sin(th), 0.0);  // on the side sin theta says
  }
}

TEST(CircumlunarGuidance, ConicVelocityHasThatPericentre) {
  // Oracle: the osculating conic of (r0, v_c) from OsculatingConic. 1e-8 relative: the conic
  // elements from a state lose ~1e4 eps near e ~ 1. Angles beyond acos(r_p/r0) ~ 86 deg (a
  // pericentre conic exists) and one beyond 180 deg (sin theta < 0).
  const Vector3d r0(25000.0, -8000.0, 3000.0);
  // The conic's plane: normal n perpendicular to r0.
  const Vector3d n = r0.cross(Vector3d(0.0, 0.3, 1.0)).cross(r0).normalized();
  for (double th : {2.0, 2.8, 3.5}) {
    const Vector3d rp = RotateIntoPlane(r0, {std::cos(th), std::sin(th)}, n, 1887.4);
    Vector6d x;
    x << r0, PericentreConicVelocity(r0, rp, n, c::kGmMoon);
    const OsculatingConic k = OsculatingConic::FromState(x, c::kGmMoon);
    EXPECT_LT((k.rp * k.e_vec.normalized() - rp).norm(), 1e-8 * rp.norm()) << th;
  }
}

TEST(CircumlunarGuidance, InsensitiveDirectionLeavesPericentreUnchanged) {
  // d rp / d eps along u_d vs along the gradient, by central differences (step 1e-6 km/s:
  // truncation ~1e-12 relative, rounding ~1e-10 km / 1e-6 = 1e-4 km per km/s). Along d the
  // derivative must vanish to that noise, i.e. < 1e-6 of the largest directional derivative.
  const Vector3d r0(25000.0, -8000.0, 3000.0);
  const Vector3d n = r0.cross(Vector3d(0.0, 0.3, 1.0)).cross(r0).normalized();
  for (double mu : {c::kGmMoon, c::kGmEarth}) {
    for (double th : {2.0, 2.8, 3.5}) {
      const Vector3d rp = RotateIntoPlane(r0, {std::cos(th), std::sin(th)}, n, 6416.0);
      const Vector3d v = PericentreConicVelocity(r0, rp, n, mu);
      const auto rp_of = [&](const Vector3d& dv) {
        Vector6d x;
        x << r0, v + dv;
        return PerigeeRadius(x, mu);
      };
      constexpr double h = 1e-6;
      const Vector3d d = InsensitiveDirection(r0, rp, n, mu);
      double largest = 0.0;
      for (int i = 0; i < 3; ++i) {
        const Vector3d e = Vector3d::Unit(i);
        largest = std::max(largest, std::abs(rp_of(h * e) - rp_of(-h * e)) / (2 * h));
      }
      const double along_d = (rp_of(h * d) - rp_of(-h * d)) / (2 * h);
      EXPECT_LT(std::abs(along_d), 1e-6 * largest) << "mu " << mu << " theta " << th;
      EXPECT_NEAR(d.dot(n), 0.0, 1e-12);  // in the plane
    }
  }
}

TEST(CircumlunarGuidance, PeriluneGuidanceZeroOnTarget) {
  // A two-body trajectory that already has perilune radius r_p in the plane eta: Delta v = 0 to
  // the accuracy of the event time (bisection to 1e-9 s) and the conic formulas, 1e-9 km/s.
  const GuidanceDynamics dyn = TwoBody(c::kGmMoon);
  const Vector6d x = LunarHyperbola(1887.4, 1.0, 5.0 * 3600.0);
  const Vector3d eta = x.head<3>().cross(x.tail<3>()).normalized();
  const Vector3d dv = PeriluneGuidance(0.0, x, 1887.4, eta, dyn);
  EXPECT_LT(dv.norm(), 1e-9);
}

TEST(CircumlunarGuidance, PeriluneGuidanceCorrectsToSecondOrder) {
  // Off target by 20 km of perilune radius and 0.5 deg of plane (tilted about r0, so eta is
  // perpendicular to r0), and by half of both. Two-body truth after Delta v:
  //  - the plane is exact: the obtained conic velocity is the actual one (Kepler propagation to
  //    the event, bisected to rounding), so v + dv is the desired conic's velocity less a
  //    component along u_d, both in the plane of r0 and the desired perilune, whose normal is
  //    eta. Bound 1e-11 rad: the perilune direction from the propagated state carries ~1e-13
  //    relative rounding (PropagateKepler over 5 h), amplified by r0 / r_p ~ 30: ~3e-12 at
  //    most. (The old bound, 1.4e-3 rad, was 16 % of the commanded 8.7e-3 rad tilt.);
  //  - the perilune radius is r_p up to second-order terms (the d-projection is first-order
  //    exact): < 1 % of the initial error, and halving the error divides the miss by 4 (ratio in
  //    [3.5, 4.5]: third-order terms are ~ error / r_p ~ 1 % of it; first order would give 2).
  const GuidanceDynamics dyn = TwoBody(c::kGmMoon);
  double miss[2];
  for (int k = 0; k < 2; ++k) {
    const double s = k == 0 ? 1.0 : 0.5;
    const Vector6d x = LunarHyperbola(1887.4 + 20.0 * s, 1.0, 5.0 * 3600.0);
    const Vector3d n0 = x.head<3>().cross(x.tail<3>()).normalized();
    const Vector3d tilt = n0.cross(x.head<3>().normalized());
    const Vector3d eta = (n0 + std::tan(0.5 * s * c::kDegToRad) * tilt).normalized();
    const Vector3d dv = PeriluneGuidance(0.0, x, 1887.4, eta, dyn);
    Vector6d y = x;
    y.tail<3>() += dv;
    miss[k] = std::abs(PerigeeRadius(y, c::kGmMoon) - 1887.4);
    EXPECT_LT(miss[k], 0.01 * 20.0 * s) << s;
    const Vector3d n1 = y.head<3>().cross(y.tail<3>()).normalized();
    EXPECT_LT((n1 - eta).norm(), 1e-11) << s;
  }
  EXPECT_GT(miss[0] / miss[1], 3.5) << miss[0] << " " << miss[1];
  EXPECT_LT(miss[0] / miss[1], 4.5) << miss[0] << " " << miss[1];
}

TEST(CircumlunarGuidance, PositionGuidanceHitsTarget) {
  // Integrator check: with two-body dynamics the Lambert law is exact: the corrected state
  // reaches the target at the target time. 1e-6 km is the Lambert solver's accuracy (1e-12
  // relative on 4e5 km, amplified ~10 by the two solutions' difference).
  const GuidanceDynamics dyn = TwoBody(c::kGmEarth);
  Vector6d x;
  x << 6563.0, 0.0, 0.0, 0.0, 10.9, 1.0;
  x = PropagateKepler(x, 5.0 * 3600.0, c::kGmEarth);
  const double tf = 45.0 * 3600.0;
  const Vector3d target =
      PropagateKepler(x, tf, c::kGmEarth).head<3>() + Vector3d(500.0, -300.0, 200.0);
  const Vector3d dv = PositionGuidance(0.0, x, tf, target, CentralBody::kEarth, dyn);
  Vector6d y = x;
  y.tail<3>() += dv;
  EXPECT_LT((PropagateKepler(y, tf, c::kGmEarth).head<3>() - target).norm(), 1e-6);
  EXPECT_GT(dv.norm(), 1e-4);  // the test is not vacuous
}

// An Earth return ellipse with perigee radius 6416 km observed `dt` s before perigee; the site
// alpha0 beyond perigee in the plane, so the nominal targets are met exactly.
struct PerigeeCase {
  Vector6d x;
  PerigeeTarget target;
};
PerigeeCase MakePerigeeCase(double dt) {
  const double rp = 6416.137;
  const double ra = 380000.0;
  const double a = 0.5 * (rp + ra);
  const double vp = std::sqrt(c::kGmEarth * (2.0 / rp - 1.0 / a));
  const Vector3d n = Vector3d(0.0, -0.45, 1.0).normalized();
  const Vector3d u = n.cross(Vector3d::UnitZ()).normalized();
  Vector6d xp;
  xp << rp * u, vp * n.cross(u);
  PerigeeCase pc;
  pc.x = PropagateKepler(xp, -dt, c::kGmEarth);
  pc.target.r_p = rp;
  pc.target.t_p0 = dt;  // perigee at t = dt, the estimate given at t = 0
  pc.target.alpha0 = 0.4;
  pc.target.u_l0 = std::cos(0.4) * u + std::sin(0.4) * n.cross(u);
  pc.target.pole = Vector3d::UnitZ();
  pc.target.earth_rate = c::kPi / 12.0 / 3600.0;
  pc.target.time_coefficient = 1e-10;
  return pc;
}

TEST(CircumlunarGuidance, PerigeeGuidanceZeroOnTarget) {
  // Every variant commands nothing on a trajectory meeting perigee radius, time and site. The
  // tolerance 1e-9 km/s is the event time (1e-9 s) times the perigee speed over the range.
  const GuidanceDynamics dyn = TwoBody(c::kGmEarth);
  const PerigeeCase pc = MakePerigeeCase(20.0 * 3600.0);
  for (PerigeeVariant v :
       {PerigeeVariant::kOriginal, PerigeeVariant::kAdjustedTime, PerigeeVariant::kImproved}) {
    PerigeeGuidanceDetail det;
    const Vector3d dv = PerigeeGuidance(0.0, pc.x, pc.target, v, dyn, &det);
    EXPECT_LT(dv.norm(), 1e-9) << static_cast<int>(v);
    EXPECT_NEAR(det.A, 0.0, 1e-9);
    EXPECT_NEAR(det.t_p, pc.target.t_p0, 1e-3);
  }
}

TEST(CircumlunarGuidance, PerigeeGuidanceLateArrivalRotatesSite) {
  // Nominal perigee time 10 min earlier than the trajectory's: the site rotates by
  // A = (pi/12 per h)(T_p - T_p0) + (alpha - alpha0)/16 (self-consistent at convergence to
  // 1e-12 rad), and the commanded plane eta contains r0 and the rotated site (1e-12).
  const GuidanceDynamics dyn = TwoBody(c::kGmEarth);
  PerigeeCase pc = MakePerigeeCase(20.0 * 3600.0);
  pc.target.t_p0 -= 600.0;
  PerigeeGuidanceDetail det;
  const Vector3d dv = PerigeeGuidance(0.0, pc.x, pc.target, PerigeeVariant::kOriginal, dyn, &det);
  const double expected_a = pc.target.earth_rate * (det.t_p - pc.target.t_p0) +
                            (det.alpha - pc.target.alpha0) / pc.target.reentry_speed_ratio;
  EXPECT_NEAR(det.A, expected_a, 1e-12);
  EXPECT_NEAR(det.A, c::kPi / 12.0 / 6.0, 0.2 * c::kPi / 72.0);  // ~2.5 deg, alpha term small
  const Vector3d u_l = Eigen::AngleAxisd(det.A, pc.target.pole) * pc.target.u_l0;
  EXPECT_NEAR(det.eta.dot(u_l), 0.0, 1e-12);
  EXPECT_NEAR(det.eta.dot(pc.x.head<3>().normalized()), 0.0, 1e-12);
  EXPECT_GT(dv.norm(), 1e-4);  // a plane change is commanded
}

// ---------------------------------------------------------------------------------------------
// Perigee guidance off target against a two-body truth built in the test (issue 20, finding 1).
// Everything below is the memo's sec. 5/7 recipe written again from textbook two-body relations
// with no call into models/circumlunar_guidance: the perigee time from Kepler's equation at the
// INITIAL state (the law finds the perigee event and applies 1b there); the site rotation A as
// the root of the scalar equation A = w (T_p - T_p0) + (alpha(A) - alpha0)/16 by bisection (the
// law iterates it); rotations by Eigen::AngleAxisd (the law: Rodrigues); the conic velocity from
// the perifocal formula v = sqrt(mu/p) (sin th P + (e + cos th) Q) with e, p from the two radii
// (the law: the memo's step-3 formula); and the insensitive direction as the in-plane normal of
// the numerical gradient of the perigee radius with respect to velocity (the law: step 4a).
namespace truth {

// Angle in [0, 2 pi) from a to b in the sense of n.
double AngleFromTo(const Vector3d& a, const Vector3d& b, const Vector3d& n) {
  const double x = std::atan2(a.cross(b).dot(n.normalized()), a.dot(b));
  return x < 0.0 ? x + 2.0 * c::kPi : x;
}

// Eccentricity vector and semi-major axis of (r, v) about mu.
Vector3d EccentricityVector(const Vector6d& x, double mu) {
  const Vector3d r = x.head<3>(), v = x.tail<3>();
  return ((v.squaredNorm() - mu / r.norm()) * r - r.dot(v) * v) / mu;
}
double SemiMajorAxis(const Vector6d& x, double mu) {
  return 1.0 / (2.0 / x.head<3>().norm() - x.tail<3>().squaredNorm() / mu);
}
double PerigeeRadiusOf(const Vector6d& x, double mu) {
  return SemiMajorAxis(x, mu) * (1.0 - EccentricityVector(x, mu).norm());
}
Vector3d PerigeeVectorOf(const Vector6d& x, double mu) {
  return PerigeeRadiusOf(x, mu) * EccentricityVector(x, mu).normalized();
}

// Time of the next perigee of an ellipse observed at time t in state x: Kepler's equation.
double NextPerigeeTime(double t, const Vector6d& x, double mu) {
  const double a = SemiMajorAxis(x, mu);
  const double e = EccentricityVector(x, mu).norm();
  const double r = x.head<3>().norm();
  const double big_e =
      std::atan2(x.head<3>().dot(x.tail<3>()) / std::sqrt(mu * a), 1.0 - r / a);  // (-pi, pi]
  const double m = big_e - e * std::sin(big_e);
  // Mean anomaly m < 0 before perigee; past it, the next perigee is one period on.
  return t + ((m > 0.0 ? 2.0 * c::kPi : 0.0) - m) / std::sqrt(mu / (a * a * a));
}

// Velocity at r0 of the conic with pericentre vector rp (plane normal m, sense of motion),
// r0 being the central angle th before pericentre: perifocal formula with true anomaly -th.
Vector3d ConicVelocity(const Vector3d& r0, const Vector3d& rp, const Vector3d& m, double mu) {
  const Vector3d P = rp.normalized();
  const Vector3d Q = m.normalized().cross(P);
  const double th = AngleFromTo(r0, rp, m);
  const double e = (r0.norm() - rp.norm()) / (rp.norm() - r0.norm() * std::cos(th));
  const double p = rp.norm() * (1.0 + e);
  return std::sqrt(mu / p) * (std::sin(th) * P + (e + std::cos(th)) * Q);
}

// Unit in-plane direction along which a velocity change leaves the perigee radius unchanged to
// first order: m x grad_v r_p (central differences, 1e-7 km/s: truncation ~1e-14, rounding
// ~1e-12 km / 1e-7 = 1e-5 of a gradient of order 1e5 s: 1e-10 relative).
Vector3d InsensitiveDirection(const Vector3d& r0, const Vector3d& v, const Vector3d& m, double mu) {
  constexpr double kStep = 1e-7;
  Vector3d grad;
  for (int i = 0; i < 3; ++i) {
    Vector6d xp, xm;
    xp << r0, v + kStep * Vector3d::Unit(i);
    xm << r0, v - kStep * Vector3d::Unit(i);
    grad(i) = (PerigeeRadiusOf(xp, mu) - PerigeeRadiusOf(xm, mu)) / (2.0 * kStep);
  }
  return m.normalized().cross(grad).normalized();
}

Vector3d Rotate(const Vector3d& v, const Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()) * v;
}

struct Expected {
  double t_p{0.0};
  double A{0.0};
  Vector3d eta{Vector3d::Zero()};
  Vector3d dv{Vector3d::Zero()};
};

// The law's result at t = 0 for the state x0 whose (full-dynamics) state at its perigee time is
// x_near (two-body: Kepler of x0), built from the relations above.
Expected PerigeeGuidance(const Vector6d& x0, double t_event, const Vector6d& x_near,
                         const PerigeeTarget& tg, PerigeeVariant variant) {
  const double mu = c::kGmEarth;
  const Vector3d r0 = x0.head<3>();
  const Vector3d rp_obt = PerigeeVectorOf(x_near, mu);
  const Vector3d h = x_near.head<3>().cross(x_near.tail<3>()).normalized();
  const double theta = AngleFromTo(r0, rp_obt, h);
  Expected out;
  out.t_p = NextPerigeeTime(t_event, x_near, mu);
  if (variant != PerigeeVariant::kOriginal) {
    out.t_p += tg.time_coefficient * r0.norm() * (tg.r_p - rp_obt.norm());
  }
  // alpha(A): angle from the obtained perigee to the rotated site in the sense of motion, as the
  // memo's psi - theta (psi: r0 -> site).
  const auto site = [&](double A) { return Rotate(tg.u_l0, tg.pole, A); };
  const auto alpha_of = [&](double A) { return AngleFromTo(r0, site(A), h) - theta; };
  const auto g = [&](double A) {
    return A - tg.earth_rate * (out.t_p - tg.t_p0) -
           (alpha_of(A) - tg.alpha0) / tg.reentry_speed_ratio;
  };
  // g is increasing (dg/dA = 1 - O(1/16)); bracket +-0.5 rad about the time term.
  double lo = tg.earth_rate * (out.t_p - tg.t_p0) - 0.5, hi = lo + 1.0;
  for (int i = 0; i < 200 && hi - lo > 1e-16; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0.0 ? hi : lo) = mid;
  }
  out.A = 0.5 * (lo + hi);
  const double alpha = alpha_of(out.A);
  out.eta = r0.cross(site(out.A)).normalized();
  if (out.eta.dot(h) < 0.0) out.eta = -out.eta;
  // Obtained perigee used by steps 3-4: as obtained, or (improved) carried into the plane of r0
  // and the site as obtained (r'_L, Figure 2).
  Vector3d rp_used = rp_obt, n_used = h;
  if (variant == PerigeeVariant::kImproved) {
    const Vector3d r_l_obt = Rotate(rp_obt, h, alpha);
    n_used = r0.cross(r_l_obt).normalized();
    if (n_used.dot(h) < 0.0) n_used = -n_used;
    rp_used = rp_obt.norm() * Rotate(r0.normalized(), n_used, theta);
  }
  const Vector3d rp_des = tg.r_p * Rotate(r0.normalized(), out.eta, theta);
  const Vector3d v_des = ConicVelocity(r0, rp_des, out.eta, mu);
  const Vector3d diff = v_des - ConicVelocity(r0, rp_used, n_used, mu);
  const Vector3d d = InsensitiveDirection(r0, v_des, out.eta, mu);
  out.dv = diff - diff.dot(d) * d;
  return out;
}

}  // namespace truth

// An off-target return: the nominal ellipse of MakePerigeeCase kicked by 2 m/s 20 h before
// perigee (perigee radius off by tens of km, plane tilted, perigee time moved), the nominal
// perigee time 10 min earlier, and a time coefficient large enough that sec. 7's Delta t_p is
// minutes (the shipped value gives fractions of a second at these errors; the formula is the
// same).
PerigeeCase OffTargetPerigeeCase() {
  PerigeeCase pc = MakePerigeeCase(20.0 * 3600.0);
  pc.x.tail<3>() += Vector3d(1.2e-3, -0.9e-3, 1.3e-3);
  pc.target.t_p0 -= 600.0;
  pc.target.time_coefficient = 3e-5;  // s/km^2: Delta t_p ~ 2 min at the ~20 km error
  return pc;
}

TEST(CircumlunarGuidance, PerigeeOracleReproducesTheConstructedPerigee) {
  // The oracle's own check: on MakePerigeeCase (perigee at t = dt by construction, radius r_p)
  // Kepler's equation from the initial state gives t = dt to 1e-6 s and the radius to 1e-6 km.
  const PerigeeCase pc = MakePerigeeCase(20.0 * 3600.0);
  EXPECT_NEAR(truth::NextPerigeeTime(0.0, pc.x, c::kGmEarth), pc.target.t_p0, 1e-6);
  EXPECT_NEAR(truth::PerigeeRadiusOf(pc.x, c::kGmEarth), pc.target.r_p, 1e-6);
}

TEST(CircumlunarGuidance, PerigeeGuidanceOffTargetMatchesTwoBodyTruth) {
  // Tolerances: t_p 1e-6 s (the law's event bisection reaches ~1e-9 s; Kepler's equation at the
  // initial state is good to ~1e-12 relative of 20 h). A 1e-8 rad and eta 2e-8: the law takes
  // the perigee direction from PericentreVector AT perigee, where its sin(phi) = sqrt(1 -
  // cos^2 phi) keeps only sqrt(eps) ~ 1e-8 (measured: theta off by 4e-8 rad, A by 2.6e-9, eta by
  // 4.3e-9; 6 cm at the perigee radius; the oracle's eccentricity vector is well conditioned);
  // a sign or axis error in the site rotation moves A by ~0.1 rad. dv 1e-7 of |dv| (the
  // oracle's numerical d to ~1e-10; the conic formulas lose ~1e4 eps at e ~ 0.97).
  const GuidanceDynamics dyn = TwoBody(c::kGmEarth);
  const PerigeeCase pc = OffTargetPerigeeCase();
  const double t_event = truth::NextPerigeeTime(0.0, pc.x, c::kGmEarth);
  const Vector6d x_near = PropagateKepler(pc.x, t_event, c::kGmEarth);
  Vector3d dv_by_variant[3];
  for (PerigeeVariant v :
       {PerigeeVariant::kOriginal, PerigeeVariant::kAdjustedTime, PerigeeVariant::kImproved}) {
    const int iv = static_cast<int>(v);
    PerigeeGuidanceDetail det;
    const Vector3d dv = PerigeeGuidance(0.0, pc.x, pc.target, v, dyn, &det);
    const truth::Expected ex = truth::PerigeeGuidance(pc.x, t_event, x_near, pc.target, v);
    EXPECT_NEAR(det.t_p, ex.t_p, 1e-6) << iv;
    EXPECT_NEAR(det.A, ex.A, 1e-8) << iv;
    EXPECT_LT((det.eta - ex.eta).norm(), 2e-8) << iv;
    EXPECT_LT((dv - ex.dv).norm(), 1e-7 * ex.dv.norm()) << iv << "\n" << dv << "\n" << ex.dv;
    dv_by_variant[iv] = dv;
  }
  // The variants differ where they should: sec. 7's time term moves t_p by k r0 (r_p - r'_p)
  // (minutes here), hence A and dv; in two-body dynamics r0 lies in the obtained plane, so the
  // r_p3 construction is the obtained perigee itself and the improved law equals procedure 2.
  EXPECT_GT((dv_by_variant[1] - dv_by_variant[0]).norm(), 1e-2 * dv_by_variant[0].norm());
  EXPECT_LT((dv_by_variant[2] - dv_by_variant[1]).norm(), 1e-9 * dv_by_variant[1].norm());
}

TEST(CircumlunarGuidance, PerigeeGuidanceOffTargetReachesTheTargetToSecondOrder) {
  // Two-body truth of the outcome: after the original law's dv the perigee radius is r_p up to
  // second-order terms (< 2 % of the initial error) and the orbit plane is eta to second order
  // (< 2 % of the initial plane error), so the site rotated by A lies in the new plane.
  const GuidanceDynamics dyn = TwoBody(c::kGmEarth);
  const PerigeeCase pc = OffTargetPerigeeCase();
  PerigeeGuidanceDetail det;
  const Vector3d dv = PerigeeGuidance(0.0, pc.x, pc.target, PerigeeVariant::kOriginal, dyn, &det);
  const double rp_error0 = std::abs(truth::PerigeeRadiusOf(pc.x, c::kGmEarth) - pc.target.r_p);
  const Vector3d n0 = pc.x.head<3>().cross(pc.x.tail<3>()).normalized();
  const double plane_error0 = std::acos(std::min(1.0, n0.dot(det.eta)));
  ASSERT_GT(rp_error0, 5.0);      // km: off target
  ASSERT_GT(plane_error0, 1e-3);  // rad
  Vector6d y = pc.x;
  y.tail<3>() += dv;
  EXPECT_LT(std::abs(truth::PerigeeRadiusOf(y, c::kGmEarth) - pc.target.r_p), 0.02 * rp_error0);
  const Vector3d n1 = y.head<3>().cross(y.tail<3>()).normalized();
  EXPECT_LT(std::acos(std::min(1.0, n1.dot(det.eta))), 0.02 * plane_error0);
}

TEST(CircumlunarGuidance, ImprovedPerigeeGuidanceUsesTheObtainedSitePlane) {
  // Dynamics that are not two-body: Kepler followed by a rotation of the whole state about the
  // pole growing at 2e-8 rad/s (a crude nodal drift, ~1.4e-3 rad over the 20 h to perigee), so
  // r0 no longer lies in the obtained orbit's plane and the improved law's r_p3 construction
  // differs from the obtained perigee. Oracle: the construction above on the same x_near.
  constexpr double kDriftRadPerS = 2e-8;
  GuidanceDynamics dyn = TwoBody(c::kGmEarth);
  const auto drift = [](double dt, const Vector6d& x) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(kDriftRadPerS * dt, Vector3d::UnitZ()).matrix();
    Vector6d y;
    y << r * x.head<3>(), r * x.tail<3>();
    return y;
  };
  dyn.propagate = [drift](double t0, const Vector6d& x0, double t1) {
    return drift(t1 - t0, PropagateKepler(x0, t1 - t0, c::kGmEarth));
  };
  // The event finder's state at the event drifts as well (the law takes step 1's state from it).
  dyn.find_event = [drift, two_body = dyn.find_event](
                       double t0, const Vector6d& x0, double t_max,
                       const std::function<double(double, const Vector6d&)>& g) {
    std::optional<TimedState> e = two_body(t0, x0, t_max, g);
    if (e) e->x = drift(e->t - t0, e->x);
    return e;
  };
  const PerigeeCase pc = OffTargetPerigeeCase();
  // r.v is rotation invariant: the event time is two-body's.
  const double t_event = truth::NextPerigeeTime(0.0, pc.x, c::kGmEarth);
  const Vector6d x_near = dyn.propagate(0.0, pc.x, t_event);
  PerigeeGuidanceDetail det;
  const Vector3d dv_improved =
      PerigeeGuidance(0.0, pc.x, pc.target, PerigeeVariant::kImproved, dyn, &det);
  const Vector3d dv_adjusted =
      PerigeeGuidance(0.0, pc.x, pc.target, PerigeeVariant::kAdjustedTime, dyn);
  const truth::Expected ex =
      truth::PerigeeGuidance(pc.x, t_event, x_near, pc.target, PerigeeVariant::kImproved);
  EXPECT_NEAR(det.t_p, ex.t_p, 1e-6);
  EXPECT_NEAR(det.A, ex.A, 1e-8);
  EXPECT_LT((dv_improved - ex.dv).norm(), 1e-7 * ex.dv.norm()) << dv_improved << "\n" << ex.dv;
  // The r_p3 term is not zero here (the test is not the two-body identity again).
  EXPECT_GT((dv_improved - dv_adjusted).norm(), 1e-3 * dv_adjusted.norm());
}

}  // namespace
}  // namespace lincov::models
