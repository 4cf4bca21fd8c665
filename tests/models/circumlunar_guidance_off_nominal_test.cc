// Seed 000's conic laws away from their nominal: CentralAngleAbout, ConicCorrection, perigee
// guidance off target, and the "no pericentre within N days" throws. Oracle: two-body truth
// (Kepler propagation and the osculating conic of models/kepler, not the laws' own formulas).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include "models/circumlunar_guidance.h"
#include "models/constants.h"
#include "models/kepler.h"
#include "tests/models/two_body_guidance.h"
#include "transition/lambert.h"

namespace lincov::models {
namespace {

namespace c = lincov::constants;

using testing::TwoBody;

// A conic with pericentre radius rp and semi-major axis a (a < 0: hyperbola) in the plane
// of normal n, at time dt after pericentre (dt < 0: before).
Vector6d Conic(double rp, double a, const Vector3d& n, double dt, double mu) {
  const Vector3d u = n.cross(Vector3d::UnitZ()).normalized();
  const double vp = std::sqrt(mu * (2.0 / rp - 1.0 / a));
  Vector6d xp;
  xp << rp * u, vp * n.normalized().cross(u);
  return PropagateKepler(xp, dt, mu);
}

TEST(CentralAngleAbout, SignedAngleInTheSenseOfMotion) {
  // Oracle: r built by rotating r0 by theta about n (Eigen::AngleAxis); lengths and the scale of
  // n must not matter, and reversing n reverses the sense. Rounding: 1e-15.
  const Vector3d n = Vector3d(0.3, -0.2, 1.0).normalized();
  const Vector3d r0 = 7000.0 * n.cross(Vector3d(1.0, 0.4, 0.0)).normalized();
  for (double th : {0.3, 1.9, 3.3, 5.9}) {
    const Vector3d r = 3.0 * (Eigen::AngleAxisd(th, n) * r0);
    const CentralAngle a = CentralAngleAbout(r0, r, 5.0 * n);
    EXPECT_NEAR(a.cos_theta, std::cos(th), 1e-15) << th;
    EXPECT_NEAR(a.sin_theta, std::sin(th), 1e-15) << th;
    EXPECT_NEAR(CentralAngleAbout(r0, r, -n).sin_theta, -std::sin(th), 1e-15) << th;
  }
}

// Perilune-like geometry for ConicCorrection: r0 on an incoming selenocentric hyperbola whose
// perilune is rp_obt; desired perilune rp_des at the same central angle in a plane tilted by
// `tilt` rad about r0, at radius rp_obt + d_radius.
struct ConicCase {
  Vector6d x;
  Vector3d rp_obt, n_obt, rp_des, eta;
};
ConicCase MakeConicCase(double d_radius, double tilt) {
  const double mu = c::kGmMoon;
  ConicCase cc;
  const Vector3d n = Vector3d(0.2, -0.3, 1.0).normalized();
  cc.x = Conic(1900.0, -mu / 1.0, n, -5.0 * 3600.0, mu);  // v_inf = 1 km/s
  const Vector3d r0 = cc.x.head<3>();
  const OsculatingConic k = OsculatingConic::FromState(cc.x, mu);
  cc.rp_obt = k.rp * k.e_vec.normalized();
  cc.n_obt = r0.cross(cc.x.tail<3>()).normalized();
  cc.eta = Eigen::AngleAxisd(tilt, r0.normalized()) * cc.n_obt;  // perpendicular to r0
  const CentralAngle th = CentralAngleAbout(r0, cc.rp_obt, cc.n_obt);
  cc.rp_des = RotateIntoPlane(r0, th, cc.eta, k.rp + d_radius);
  return cc;
}

TEST(ConicCorrection, ZeroWhenObtainedIsDesired) {
  const ConicCase cc = MakeConicCase(0.0, 0.0);
  const Vector3d dv =
      ConicCorrection(cc.x.head<3>(), cc.rp_obt, cc.n_obt, cc.rp_obt, cc.n_obt, c::kGmMoon);
  EXPECT_EQ(dv.norm(), 0.0);  // the same two velocities, subtracted
}

TEST(ConicCorrection, ReachesTheDesiredPericentreToSecondOrder) {
  // In two-body dynamics the obtained conic velocity is the actual velocity, so v + dv is the
  // desired conic's velocity less its insensitive component: its plane is exactly that of r0 and
  // rp_des (normal eta: 1e-12 rad of rounding), and its pericentre radius misses |rp_des| only by
  // the second-order effect of that component. Convergence order: halving the error (radius and
  // tilt together) divides the miss by 4 (2nd order): ratio in [3.5, 4.5] (third-order terms are
  // ~ error / scale ~ 1 % of it; the first-order term would give 2). Oracle: OsculatingConic.
  double miss[2];
  for (int k = 0; k < 2; ++k) {
    const double s = k == 0 ? 1.0 : 0.5;
    const ConicCase cc = MakeConicCase(40.0 * s, 0.01 * s);
    const Vector3d dv =
        ConicCorrection(cc.x.head<3>(), cc.rp_des, cc.eta, cc.rp_obt, cc.n_obt, c::kGmMoon);
    Vector6d y = cc.x;
    y.tail<3>() += dv;
    const OsculatingConic after = OsculatingConic::FromState(y, c::kGmMoon);
    miss[k] = std::abs(after.rp - cc.rp_des.norm());
    const Vector3d n1 = y.head<3>().cross(y.tail<3>()).normalized();
    EXPECT_LT((n1 - cc.eta).norm(), 1e-12) << "scale " << s;
    EXPECT_LT(miss[k], 0.05 * 40.0 * s) << "scale " << s;  // < 5 % of the error corrected
  }
  EXPECT_GT(miss[1], 0.0);
  EXPECT_GT(miss[0] / miss[1], 3.5) << miss[0] << " " << miss[1];
  EXPECT_LT(miss[0] / miss[1], 4.5) << miss[0] << " " << miss[1];
}

// An Earth-return ellipse with perigee radius rp_actual observed dt before perigee, and targets
// for a perigee of 6416.137 km at the trajectory's own perigee time, site alpha0 = 0.4 rad beyond
// the obtained perigee (as circumlunar_guidance_test's MakePerigeeCase, with a radius error).
struct PerigeeCase {
  Vector6d x;
  PerigeeTarget target;
};
PerigeeCase MakePerigeeCase(double rp_actual, double dt) {
  const Vector3d n = Vector3d(0.0, -0.45, 1.0).normalized();
  const double ra = 380000.0;
  PerigeeCase pc;
  pc.x = Conic(rp_actual, 0.5 * (rp_actual + ra), n, -dt, c::kGmEarth);
  const Vector3d u = n.cross(Vector3d::UnitZ()).normalized();
  pc.target.r_p = 6416.137;
  pc.target.t_p0 = dt;
  pc.target.alpha0 = 0.4;
  pc.target.u_l0 = std::cos(0.4) * u + std::sin(0.4) * n.cross(u);
  pc.target.pole = Vector3d::UnitZ();
  pc.target.earth_rate = c::kPi / 12.0 / 3600.0;
  pc.target.time_coefficient = 1e-10;
  return pc;
}

TEST(PerigeeGuidance, OffNominalRadiusCorrectedToSecondOrderInEveryVariant) {
  // 20 and 10 km of perigee-radius error, 20 h before perigee. Two-body truth after the
  // correction: the orbit's plane is the commanded eta (r0 and the desired perigee span it, and
  // in two-body the obtained conic velocity, also in the improved variant's r_p3 construction
  // whose plane is then the obtained one, is the actual velocity): 1e-12 rad. The perigee radius
  // misses r_p by a second-order amount: < 5 % of the error, and halving the error divides the
  // miss by 4 (ratio in [3.5, 4.5], see ConicCorrection's test). Here the time term of the
  // adjusted and improved variants is nonzero (k r0 (r_p - r'_p) = 1e-10 x 3e5 x 20 = 6e-4 s), so
  // the three variants command different sites; all must meet the radius.
  const GuidanceDynamics dyn = TwoBody(c::kGmEarth);
  for (PerigeeVariant variant :
       {PerigeeVariant::kOriginal, PerigeeVariant::kAdjustedTime, PerigeeVariant::kImproved}) {
    double miss[2];
    for (int k = 0; k < 2; ++k) {
      const double err = k == 0 ? 20.0 : 10.0;
      const PerigeeCase pc = MakePerigeeCase(6416.137 + err, 20.0 * 3600.0);
      PerigeeGuidanceDetail det;
      const Vector3d dv = PerigeeGuidance(0.0, pc.x, pc.target, variant, dyn, &det);
      EXPECT_NEAR(det.r_p_obtained, 6416.137 + err, 1e-6);  // the obtained perigee, two-body
      Vector6d y = pc.x;
      y.tail<3>() += dv;
      const Vector3d n1 = y.head<3>().cross(y.tail<3>()).normalized();
      EXPECT_LT((n1 - det.eta).norm(), 1e-12) << static_cast<int>(variant);
      miss[k] = std::abs(PerigeeRadius(y, c::kGmEarth) - pc.target.r_p);
      EXPECT_LT(miss[k], 0.05 * err) << static_cast<int>(variant) << " err " << err;
    }
    EXPECT_GT(miss[0] / miss[1], 3.5)
        << static_cast<int>(variant) << ": " << miss[0] << " " << miss[1];
    EXPECT_LT(miss[0] / miss[1], 4.5)
        << static_cast<int>(variant) << ": " << miss[0] << " " << miss[1];
  }
}

TEST(PerigeeGuidance, ThrowsWithoutPerigeeWithinFiveDays) {
  // An outbound geocentric hyperbola (1 h after perigee): r.v > 0 for ever, no perigee ahead.
  const GuidanceDynamics dyn = TwoBody(c::kGmEarth);
  const Vector6d x =
      Conic(6600.0, -c::kGmEarth / 4.0, Vector3d(0.1, 0.2, 1.0), 3600.0, c::kGmEarth);
  try {
    PerigeeGuidance(0.0, x, MakePerigeeCase(6416.137, 3600.0).target, PerigeeVariant::kOriginal,
                    dyn);
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no perigee within 5 days"), std::string::npos)
        << e.what();
  }
}

TEST(PeriluneGuidance, ThrowsWithoutPeriluneWithinFourDays) {
  // An outbound selenocentric hyperbola (1 h after perilune): no perilune ahead.
  const GuidanceDynamics dyn = TwoBody(c::kGmMoon);
  const Vector6d x = Conic(1900.0, -c::kGmMoon, Vector3d(0.1, 0.2, 1.0), 3600.0, c::kGmMoon);
  try {
    PeriluneGuidance(0.0, x, 1887.4, Vector3d::UnitZ(), dyn);
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no perilune within 4 days"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace lincov::models
