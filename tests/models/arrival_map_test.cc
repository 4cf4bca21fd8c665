#include "models/arrival_map.h"

#include <gtest/gtest.h>

#include "models/constants.h"
#include "models/earth_rotation.h"
#include "models/kepler.h"
#include "models/landing.h"
#include "tests/test_util.h"

namespace lincov::models {
namespace {

using lincov::testing::CentralDifferenceJacobian;
using lincov::testing::CompareMatrices;
using lincov::testing::Tolerance;
namespace c = lincov::constants;

// A synthetic return: site at 13.2 deg declination, track azimuth 64 deg, phi 0.44 rad, V_p of a
// 38 km perigee lunar return; the pole is the GCRS z axis and t_L,ref = 0.
struct Fixture {
  ArrivalGeometry g;
  Vector4d zeta;
  Fixture() {
    const double dec = 13.2 * c::kDegToRad, ra = 0.7;
    g.site_unit_ref =
        Vector3d(std::cos(dec) * std::cos(ra), std::cos(dec) * std::sin(ra), std::sin(dec));
    g.pole = Vector3d::UnitZ();
    g.perigee_radius = c::kRadiusEarth + 38.0;
    g.landing_time_ref = 0.0;
    zeta << 0.44, 64.0 * c::kDegToRad, 0.0, 11.1038;
    // Reference perigee time = the map's own perigee time, so (A8)'s time offset is zero.
    double nu = 0, dt_ep = 0;
    EntryToPerigee(g.perigee_radius, zeta(3), g.entry_radius, g.mu, &nu, &dt_ep);
    g.perigee_time_ref = -FlightTimeFromEntry(zeta(0)) + dt_ep;
  }
};

// Oracle: central differences of the map itself. Steps 1e-6 rad, 1e-3 s, 1e-6 km/s: the map is
// smooth on scales of 1 rad, 1e3 s and 1 km/s, so truncation ~1e-12 relative; round-off
// ~1e-16 * 7000 km / 1e-6 ~ 1e-6 km/rad against entries of ~1e3: 1e-8 relative per column.
TEST(ArrivalMap, JacobianMatchesCentralDifferences) {
  const Fixture f;
  const Matrix64d jac = ArrivalJacobian(f.zeta, f.g);
  Eigen::VectorXd h(4);
  h << 1e-6, 1e-6, 1e-3, 1e-6;
  const Eigen::MatrixXd fd = CentralDifferenceJacobian(
      [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
        return ArrivalMap<double>(Vector4d(z), f.g);
      },
      Eigen::VectorXd(f.zeta), h);
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(CompareMatrices(jac.col(k), fd.col(k), 1e-7, Tolerance::kRelative)) << k;
  }
}

// Oracle: the seed's closed form (A9)-(A14), with DESIGN.md's corrections (u_v toward the site,
// the second "V_p" of (A8) the perigee acceleration) and t_F slope 0.00933 d/rad in seconds.
// Columns phi, alpha, t_L do not involve the conic's V_p dependence and must agree to rounding;
// the V_p column differs from the closed form's [0; u_v] by the terms through nu_E(V_p) and
// dt_Ep(V_p), which the seed's fixed 12 deg / 122 s leave out: checked separately.
TEST(ArrivalMap, ClosedFormOfTheSeed) {
  const Fixture f;
  const Matrix64d jac = ArrivalJacobian(f.zeta, f.g);
  const Vector6d x = ArrivalMap<double>(f.zeta, f.g);
  const Vector3d rp = x.head<3>(), vp = x.tail<3>();
  const Vector3d u_v = vp.normalized();
  const Vector3d a_p = -f.g.mu * rp / std::pow(rp.norm(), 3);
  const double slope = FlightTimeSlope();  // s/rad
  const Vector3d& u_l = f.g.site_unit_ref;
  Matrix64d closed;
  closed.block<3, 1>(0, 0) = -rp.norm() * u_v + slope * vp;  // (A11) + (A8)
  closed.block<3, 1>(3, 0) = vp.norm() * rp.normalized() + slope * a_p;
  // (A12): rotation of the plane about u_L by alpha; the sign follows from c = N cos a + E sin a
  // (alpha increases towards east, i.e. a rotation about -u_L).
  closed.block<3, 1>(0, 1) = rp.cross(u_l);
  closed.block<3, 1>(3, 1) = vp.cross(u_l);
  // (A13) + (A8): rotation about the pole, and the later perigee passage.
  closed.block<3, 1>(0, 2) = f.g.omega * f.g.pole.cross(rp) - vp;
  closed.block<3, 1>(3, 2) = f.g.omega * f.g.pole.cross(vp) - a_p;
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(CompareMatrices(jac.col(k), closed.col(k), 1e-12, Tolerance::kRelative)) << k;
  }
  // V_p column: (A14) [0; u_v] plus the rotation by -d nu_E/dV_p and the timing by d dt_Ep/dV_p.
  const double h = 1e-6;
  double nu_p, dt_p, nu_m, dt_m;
  EntryToPerigee(f.g.perigee_radius, f.zeta(3) + h, f.g.entry_radius, f.g.mu, &nu_p, &dt_p);
  EntryToPerigee(f.g.perigee_radius, f.zeta(3) - h, f.g.entry_radius, f.g.mu, &nu_m, &dt_m);
  const double dnu = (nu_p - nu_m) / (2 * h), ddt = (dt_p - dt_m) / (2 * h);
  Vector6d col4;
  col4.head<3>() = rp.norm() * u_v * dnu - vp * ddt;
  col4.tail<3>() = u_v - vp.norm() * rp.normalized() * dnu - a_p * ddt;
  EXPECT_TRUE(CompareMatrices(jac.col(3), col4, 1e-7, Tolerance::kRelative));
}

// Oracle: the landing model of App. D (models/landing.h), evaluated on trajectories the map
// builds for perturbed arrival parameters: they land at the site (zero crossrange), at
// phi + dphi and t_L + dt_L, with the constrained perigee radius, to first order. The map is
// linear in time at perigee ((A8)), so steps must be small: residuals are second order
// (measured: dphi 1e-5 -> 5e-10 rad error; dt_L 0.1 s -> 7e-8 rad).
TEST(ArrivalMap, PerturbedArrivalsLandAtTheSite) {
  const Fixture f;
  const EarthRotation earth(0.0);
  // A site whose GCRS direction at t = 0 is f.g.site_unit_ref, rotating about z: build the
  // Earth-fixed vector from the EarthRotation at t = 0 (pole ~ z for J2000 to 0.0003 rad — use
  // the model's pole to be exact).
  ArrivalGeometry g = f.g;
  g.pole = earth.Pole();
  LandingSite site;
  site.unit_itrs = earth.ItrsToGcrs(0.0).transpose() * g.site_unit_ref;
  const double steps[4] = {1e-5, 1e-5, 0.1, 1e-5};
  for (int k = 0; k < 4; ++k) {
    Vector4d z = f.zeta;
    z(k) += steps[k];
    const Vector6d xp = ArrivalMap<double>(z, g);
    // Back from reference perigee time to the entry radius (two-body, as App. D step 1).
    const Vector6d xb = PropagateKepler(xp, -400.0, g.mu);
    const auto dt = TimeToRadius(xb, g.entry_radius, g.mu);
    ASSERT_TRUE(dt.has_value());
    const Vector6d xe = PropagateKepler(xb, *dt, g.mu);
    const LandingConditions lc = EvaluateLanding(g.perigee_time_ref - 400.0 + *dt, xe, earth, site);
    EXPECT_NEAR(lc.entry_range_angle, z(0), 1e-6) << k;
    EXPECT_NEAR(lc.landing_time, z(2), 1e-3) << k;
    EXPECT_NEAR(lc.crossrange_km, 0.0, 1e-3) << k;
    EXPECT_NEAR(PerigeeRadius(xe, g.mu), g.perigee_radius, 1e-3) << k;
  }
}

// Sign convention (DESIGN.md (A2)-(A3)): the vehicle moves toward the site, i.e. at perigee
// (phi_p > 0 before the site) the velocity has a positive component along u_L.
TEST(ArrivalMap, VehicleMovesTowardTheSite) {
  const Fixture f;
  const Vector6d x = ArrivalMap<double>(f.zeta, f.g);
  EXPECT_GT(x.tail<3>().dot(f.g.site_unit_ref), 0.0);
  EXPECT_LT(x.head<3>().dot(x.tail<3>()), 1e-9);  // at perigee
}

}  // namespace
}  // namespace lincov::models
