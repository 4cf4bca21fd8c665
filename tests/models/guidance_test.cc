#include "models/guidance.h"

#include <gtest/gtest.h>

#include <random>

#include "models/arrival_map.h"
#include "models/constants.h"
#include "models/kepler.h"
#include "models/landing.h"
#include "tests/test_util.h"

namespace lincov::models {
namespace {

using lincov::testing::CompareMatrices;
using lincov::testing::Tolerance;
namespace c = lincov::constants;

// Two-body lunar-return geometry: perigee state from the arrival map, STMs from Kepler (exact,
// symplectic), so the identities below hold to rounding.
struct Geometry {
  ArrivalGeometry g;
  Vector4d zeta;
  Vector6d x_p;
  Geometry() {
    const double dec = 13.2 * c::kDegToRad, ra = 0.7;
    g.site_unit_ref =
        Vector3d(std::cos(dec) * std::cos(ra), std::cos(dec) * std::sin(ra), std::sin(dec));
    g.perigee_radius = c::kRadiusEarth + 38.0;
    zeta << 0.44, 64.0 * c::kDegToRad, 0.0, 11.1038;
    double nu = 0, dt_ep = 0;
    EntryToPerigee(g.perigee_radius, zeta(3), g.entry_radius, g.mu, &nu, &dt_ep);
    g.perigee_time_ref = -FlightTimeFromEntry(zeta(0)) + dt_ep;
    x_p = ArrivalMap<double>(zeta, g);
  }
  // Phi(t_p + dt, t_p) (dt < 0: before perigee).
  Matrix6d PhiFromPerigee(double dt) const { return KeplerStm(x_p, dt, g.mu); }
  Vector6d StateAt(double dt) const { return PropagateKepler(x_p, dt, g.mu); }
};

Matrix63d B() {
  Matrix63d b = Matrix63d::Zero();
  b.bottomRows<3>() = Matrix3d::Identity();
  return b;
}

Vector6d RandomDeviation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d x;
  for (int i = 0; i < 3; ++i) x(i) = 10.0 * n(rng);  // km
  for (int i = 3; i < 6; ++i) x(i) = 1e-3 * n(rng);  // km/s
  return x;
}

// Oracle: the linear map itself. After v_d = G x the predicted position deviation at reference
// perigee, [Phi1 Phi2](x + B v_d), is zero (FTA's definition); rounding of Phi2^-1 Phi1 with
// Phi ~ 1e5 s: 1e-9 km on 10 km.
TEST(Guidance, FtaNullsPerigeePositionDeviation) {
  const Geometry geo;
  std::mt19937_64 rng(1);
  for (double hours : {-40.0, -20.0, -8.6}) {
    const Matrix6d phi_tp_t = geo.PhiFromPerigee(hours * 3600.0).inverse();
    const Matrix36d G = FtaGain(phi_tp_t);
    for (int k = 0; k < 5; ++k) {
      const Vector6d x = RandomDeviation(rng);
      const Vector6d at_tp = phi_tp_t * (x + B() * G * x);
      EXPECT_LT(at_tp.head<3>().norm(), 1e-8) << hours;
    }
  }
  // At perigee itself Phi2 = 0: a clear error, not a NaN.
  EXPECT_THROW(FtaGain(Matrix6d::Identity()), GuidanceSingularity);
}

// Oracle: identities of the generalized inverse (DESIGN.md: psi psi* is a projection).
TEST(Guidance, GeneralizedInverseIdentities) {
  const Geometry geo;
  const Matrix64d psi_p = ArrivalJacobian(geo.zeta, geo.g);
  const FlsGuidance fls = ComputeFlsGuidance(geo.PhiFromPerigee(-20 * 3600.0), psi_p);
  EXPECT_TRUE(CompareMatrices(fls.psi_star * fls.psi, Matrix4d::Identity(), 1e-10));
  EXPECT_TRUE(
      CompareMatrices(fls.psi * fls.psi_star * fls.psi, fls.psi, 1e-10, Tolerance::kRelative));
  const Matrix6d proj = fls.psi * fls.psi_star;
  EXPECT_TRUE(CompareMatrices(proj * proj, proj, 1e-9, Tolerance::kRelative));
  EXPECT_NEAR(fls.u.norm(), 1.0, 1e-15);
  // The law never corrects along u.
  EXPECT_LT((fls.u.transpose() * fls.G).norm(), 1e-12 * fls.G.norm());
}

// Oracle: the definition of FLS. After the correction, the state lies in the family psi zeta
// (psi psi* x+ = x+), i.e. on a trajectory that lands at the site with zero crossrange, R_p and
// D_L unchanged; and of all such the correction is the smallest (zeta_4 optimal, (A26)).
TEST(Guidance, FlsCorrectedStateIsInTheLandingFamily) {
  const Geometry geo;
  const Matrix64d psi_p = ArrivalJacobian(geo.zeta, geo.g);
  std::mt19937_64 rng(2);
  for (double hours : {-40.0, -20.0, -8.6}) {
    const FlsGuidance fls = ComputeFlsGuidance(geo.PhiFromPerigee(hours * 3600.0), psi_p);
    for (int k = 0; k < 5; ++k) {
      const Vector6d x = RandomDeviation(rng);
      const Vector3d dv = fls.G * x;
      const Vector6d xp = x + B() * dv;
      EXPECT_TRUE(CompareMatrices(fls.psi * fls.psi_star * xp, xp, 1e-9, Tolerance::kRelative));
      // Minimality: moving zeta_4 by +-eps along the family costs more.
      const Vector4d zeta = fls.psi_star * xp;
      for (double eps : {-1e-4, 1e-4}) {
        Vector4d z2 = zeta;
        z2(3) += eps;
        // State with the same position and arrival parameters z2: solve position, read velocity.
        const Vector3d zeta13 = fls.psi.topLeftCorner<3, 3>().inverse() *
                                (x.head<3>() - fls.psi.topRightCorner<3, 1>() * z2(3));
        Vector4d z3;
        z3 << zeta13, z2(3);
        const Vector3d dv2 = (fls.psi * z3).tail<3>() - x.tail<3>();
        EXPECT_GE(dv2.norm(), dv.norm() * (1.0 - 1e-12));
      }
    }
  }
}

// Oracle: nonlinear two-body flight and the landing model. A deviation corrected by the FLS law
// at 20 h before perigee, flown to entry with Kepler, lands at the site with crossrange and
// perigee-radius error second order in the deviation. Convergence order: one random deviation
// direction at scales 4e-2, 2e-2, 1e-2 (position ~0.4 km, velocity ~4e-5 km/s at the largest):
// each halving must divide the miss by 4 (ratio in [3, 5]: third-order terms are ~ scale x 1 %
// of it, and the rounding floor of Kepler + landing, ~1e-9 km, is 1e-3 of the smallest miss);
// a first-order error in G would give ratio 2. Absolute bound as before: < 0.05 x scale.
TEST(Guidance, FlsCorrectionLandsAtTheSiteNonlinear) {
  const Geometry geo;
  const EarthRotation earth(0.0);
  ArrivalGeometry g = geo.g;
  g.pole = earth.Pole();
  const Vector6d x_p = ArrivalMap<double>(geo.zeta, g);
  LandingSite site;
  site.unit_itrs = earth.ItrsToGcrs(0.0).transpose() * g.site_unit_ref;
  const double dt = -20 * 3600.0;
  const Matrix64d psi_p = ArrivalJacobian(geo.zeta, g);
  const FlsGuidance fls = ComputeFlsGuidance(KeplerStm(x_p, dt, g.mu), psi_p);
  const Vector6d x_ref = PropagateKepler(x_p, dt, g.mu);
  std::mt19937_64 rng(3);
  const Vector6d direction = RandomDeviation(rng);
  const double scales[] = {4e-2, 2e-2, 1e-2};
  double crossrange[3], radius[3];
  for (int k = 0; k < 3; ++k) {
    const Vector6d x = scales[k] * direction;
    Vector6d actual = x_ref + x;
    actual.tail<3>() += fls.G * x;
    const auto to_entry = TimeToRadius(actual, g.entry_radius, g.mu);
    ASSERT_TRUE(to_entry.has_value());
    const Vector6d xe = PropagateKepler(actual, *to_entry, g.mu);
    const LandingConditions lc =
        EvaluateLanding(g.perigee_time_ref + dt + *to_entry, xe, earth, site);
    crossrange[k] = std::abs(lc.crossrange_km);
    radius[k] = std::abs(PerigeeRadius(xe, g.mu) - g.perigee_radius);
    EXPECT_LT(crossrange[k], 0.05 * scales[k]) << scales[k];
    EXPECT_LT(radius[k], 0.05 * scales[k]) << scales[k];
  }
  for (int k = 0; k + 1 < 3; ++k) {
    EXPECT_GT(crossrange[k] / crossrange[k + 1], 3.0) << crossrange[k] << " " << crossrange[k + 1];
    EXPECT_LT(crossrange[k] / crossrange[k + 1], 5.0) << crossrange[k] << " " << crossrange[k + 1];
    EXPECT_GT(radius[k] / radius[k + 1], 3.0) << radius[k] << " " << radius[k + 1];
    EXPECT_LT(radius[k] / radius[k + 1], 5.0) << radius[k] << " " << radius[k + 1];
  }
}

// The seed's remark after (C16): a trajectory corrected at t_{n-1} needs no correction at t_n:
// G_n Phi(t_n, t_{n-1}) (I + B G_{n-1}) = 0, for both laws (exact Kepler STMs).
TEST(Guidance, CorrectedTrajectoryNeedsNoFurtherCorrection) {
  const Geometry geo;
  const Matrix64d psi_p = ArrivalJacobian(geo.zeta, geo.g);
  const double t1 = -40 * 3600.0, t2 = -20 * 3600.0;
  const Matrix6d phi_1p = geo.PhiFromPerigee(t1), phi_2p = geo.PhiFromPerigee(t2);
  const Matrix6d phi_21 = phi_2p * phi_1p.inverse();
  const Matrix6d I = Matrix6d::Identity();
  {
    const Matrix36d g1 = FtaGain(phi_1p.inverse()), g2 = FtaGain(phi_2p.inverse());
    const Eigen::Matrix<double, 3, 6> m = g2 * phi_21 * (I + B() * g1);
    EXPECT_LT(m.cwiseAbs().maxCoeff(), 1e-10 * g2.cwiseAbs().maxCoeff()) << "FTA\n" << m;
  }
  {
    const Matrix36d g1 = ComputeFlsGuidance(phi_1p, psi_p).G;
    const Matrix36d g2 = ComputeFlsGuidance(phi_2p, psi_p).G;
    const Eigen::Matrix<double, 3, 6> m = g2 * phi_21 * (I + B() * g1);
    EXPECT_LT(m.cwiseAbs().maxCoeff(), 1e-9 * g2.cwiseAbs().maxCoeff()) << "FLS\n" << m;
  }
}

}  // namespace
}  // namespace lincov::models
