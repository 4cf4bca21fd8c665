#include "models/circumlunar_guidance.h"

#include <gtest/gtest.h>

#include <cmath>

#include "models/constants.h"
#include "models/kepler.h"
#include "transition/lambert.h"

namespace lincov::models {
namespace {

namespace c = lincov::constants;

// Two-body dynamics about one body at the origin (the Moon's state is zero when mu is the
// Moon's), Kepler propagation and an event finder by sampling and bisection: independent of the
// numerical propagator the flight uses.
GuidanceDynamics TwoBody(double mu) {
  GuidanceDynamics d;
  d.propagate = [mu](double t0, const Vector6d& x0, double t1) {
    return PropagateKepler(x0, t1 - t0, mu);
  };
  d.find_event =
      [mu](double t0, const Vector6d& x0, double t_max,
           const std::function<double(double, const Vector6d&)>& g) -> std::optional<double> {
    constexpr double kSampleS = 600.0;
    double a = t0, ga = g(t0, x0);
    for (double b = t0 + kSampleS; b <= t_max; b += kSampleS) {
      const double gb = g(b, PropagateKepler(x0, b - t0, mu));
      if ((ga <= 0.0) != (gb <= 0.0)) {
        double lo = a, hi = b;
        for (int i = 0; i < 80; ++i) {
          const double m = 0.5 * (lo + hi);
          const double gm = g(m, PropagateKepler(x0, m - t0, mu));
          if ((ga <= 0.0) != (gm <= 0.0))
            hi = m;
          else
            lo = m;
        }
        return 0.5 * (lo + hi);
      }
      a = b;
      ga = gb;
    }
    return std::nullopt;
  };
  d.moon = [](double) { return BodyState{Vector3d::Zero(), Vector3d::Zero()}; };
  d.lambert_v1 = [](const Vector3d& r1, const Vector3d& r2, double tof, double m,
                    const Vector3d& n) { return transition::SolveLambert(r1, r2, tof, m, n).v1; };
  return d;
}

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

}  // namespace
}  // namespace lincov::models
