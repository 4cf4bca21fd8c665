#include "models/mars_dynamics.h"

#include <erfa.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <memory>

#include "models/constants.h"
#include "models/kepler.h"
#include "models/time_scales.h"
#include "transition/propagator.h"

namespace lincov::models {
namespace {

namespace c = constants;

/// 1971-11-14 00:18 UTC (Mariner 9 at Mars; configs/hamer1972.yaml's periapsis time).
double ArrivalTdb() { return UtcIsoToTdbSeconds("1971-11-14T00:18:00"); }

/// The osculating periapsis radius of x (km) about Mars, from h and e (test's own formula).
double PeriapsisRadius(const Vector6d& x) {
  const Vector3d r = x.head<3>(), v = x.tail<3>();
  const Vector3d h = r.cross(v);
  const Vector3d e = v.cross(h) / c::kGmMars - r.normalized();
  return h.squaredNorm() / c::kGmMars / (1.0 + e.norm());
}

/// The Sun from Mars, km, GCRS axes: minus the heliocentric Mars of eraPlan94 (called here, not
/// through models/ephemeris), TDB as a two-part Julian date.
Vector3d SunFromMarsByHand(double t_tdb) {
  double pv[2][3];
  eraPlan94(c::kJ2000Jd, t_tdb / c::kSecondsPerDay, 4, pv);  // 4: Mars
  return -c::kAuKm * Vector3d(pv[0][0], pv[0][1], pv[0][2]);
}

/// A seed-like approach hyperbola at periapsis (r_p 4388 km, V_inf 2.9 km/s), tilted so that the
/// Sun is neither in nor normal to its plane: test data, not the scenario's builder.
Vector6d Periapsis() {
  const double rp = 4388.0, vinf = 2.9;
  const Matrix3d rot = Eigen::AngleAxisd(0.7, Vector3d(1, 2, -0.5).normalized()).toRotationMatrix();
  Vector6d x;
  x << rot * Vector3d(rp, 0, 0), rot * Vector3d(0, std::sqrt(vinf * vinf + 2 * c::kGmMars / rp), 0);
  return x;
}

TEST(MarsDynamicsTest, SunTableMatchesErfaBetweenNodes) {
  const double t0 = ArrivalTdb() - 12 * c::kSecondsPerDay, t1 = ArrivalTdb();
  const double step = 0.25 * c::kSecondsPerDay;
  const SunFromMarsTable table(t0, t1, step);
  double worst = 0.0;
  for (double t = t0 + 0.37 * step; t < t1; t += 0.61 * step) {
    worst = std::max(worst, (table.Position(t) - SunFromMarsErfa(t).r).norm());
  }
  // Hermite cubic error bound (h n)^4 |r_s| / 384 ~ 2e-5 km for h = 0.25 day, n = 1.06e-7
  // rad/s, |r_s| = 2.2e8 km; 1e-3 km leaves 50x for the eccentric orbit's higher derivatives.
  EXPECT_LT(worst, 1e-3);
  // The Sun is about 1.4 AU from Mars in November 1971 (eraPlan94; Mars' perihelion was Sept.).
  EXPECT_NEAR(table.Position(t1).norm() / c::kAuKm, 1.4, 0.05);
  EXPECT_THROW(table.Position(t1 + 1.0), std::out_of_range);
}

/// A body fixed at one position (km from Mars), for the acceleration tests.
class FixedBody : public BodyPositionSource {
 public:
  explicit FixedBody(const Vector3d& r) : r_(r) {}
  Vector3d Position(double /*t_tdb*/) const override { return r_; }

 private:
  Vector3d r_;
};

/// The approach's propagator (Mars, and the Sun when a table is given) at the scenario's
/// tolerances (configs/hamer1972.yaml: rel 1e-12, abs 1e-9 km, km/s).
transition::Propagator MarsPropagator(std::shared_ptr<const SunFromMarsTable> sun) {
  return transition::Propagator(MarsApproachGravity(std::move(sun)),
                                transition::PropagatorOptions{1e-12, 1e-9});
}

// The Sun's acceleration in the Mars-centred gravity (PointMassGravity with the Sun from a
// position source, less the Mars term) against the gradient of the tidal potential
// U = gm (1/|r_b - r| - r . r_b / |r_b|^3) by central differences (independent formula).
TEST(MarsDynamicsTest, SunAccelerationIsTheGradientOfTheTidalPotential) {
  const Vector3d rb(1.5e8, -1.2e8, 4.0e7);
  const PointMassGravity gravity(
      c::kGmMars, {{Body::kSun, c::kGmSun, std::make_shared<const FixedBody>(rb)}}, nullptr);
  auto u = [&](const Vector3d& r) {
    return c::kGmSun * (1.0 / (rb - r).norm() - r.dot(rb) / std::pow(rb.norm(), 3));
  };
  for (const Vector3d& r : {Vector3d(5.7e5, 1e4, -2e3), Vector3d(-2e6, 3e5, 1e6)}) {
    const Vector3d a = gravity.Acceleration(0.0, r) + c::kGmMars / std::pow(r.norm(), 3) * r;
    Vector3d fd;
    const double h = 10.0;  // km: U'''h^2/6 ~ gm h^2/d^4 ~ 5e-17 km/s^2, far below |a| ~ 1e-8
    for (int i = 0; i < 3; ++i) {
      Vector3d e = Vector3d::Zero();
      e(i) = h;
      fd(i) = (u(r + e) - u(r - e)) / (2 * h);
    }
    // Rounding: U ~ gm/d ~ 900 km^2/s^2 differenced at 1e-16 relative over 2h: ~5e-15 km/s^2,
    // i.e. ~1e-6 of |a| at r = 5.7e5 km.
    EXPECT_LT((a - fd).norm(), 1e-5 * a.norm()) << "r = " << r.transpose();
    // The tidal field is linear in r near the central body: a ~ gm/d^3 (3 (r.u)u - r).
    const Vector3d uh = rb.normalized();
    const double d3 = std::pow(rb.norm(), 3);
    const Vector3d tidal = c::kGmSun / d3 * (3 * r.dot(uh) * uh - r);
    EXPECT_LT((a - tidal).norm(), 0.05 * tidal.norm());  // next order ~ 1.5 |r|/d < 2 %
  }
  // Two-body without a table: the Mars term alone; the Sun from the table at its positions.
  const Vector3d r(5.7e5, 1e4, -2e3);
  EXPECT_EQ(MarsApproachGravity(nullptr).third_bodies().size(), 0u);
  const double t = ArrivalTdb();
  const auto table = std::make_shared<const SunFromMarsTable>(t - c::kSecondsPerDay,
                                                              t + c::kSecondsPerDay, 3600.0);
  const PointMassGravity fixed(
      c::kGmMars, {{Body::kSun, c::kGmSun, std::make_shared<const FixedBody>(table->Position(t))}},
      nullptr);
  EXPECT_EQ(MarsApproachGravity(table).Acceleration(t, r), fixed.Acceleration(t, r));
}

TEST(MarsDynamicsTest, TwoBodyPropagationMatchesKepler) {
  const transition::Propagator dyn = MarsPropagator(nullptr);
  const Vector6d xp = Periapsis();
  const double t10 = 10 * c::kSecondsPerDay;
  const Vector6d x = dyn.Propagate(0.0, xp, -t10);
  const Vector6d xk = PropagateKepler(xp, -t10, c::kGmMars);
  // 1e-12 relative per step over ~1e2 steps at 2.5e6 km: ~1e-3 km; 0.1 km is generous.
  EXPECT_LT((x - xk).head<3>().norm(), 0.1);
}

// The approach hyperbola's B-plane vector B = (|h| / V_inf) (S x h_hat) and V_inf (test's own
// formulas): S = e_hat / e + sqrt(1 - 1/e^2) (h_hat x e_hat) is the incoming asymptote. Both are
// constants of two-body motion, and the periapsis radius follows from them exactly:
// r_p = (mu / V_inf^2) (sqrt(1 + b^2 V_inf^4 / mu^2) - 1).
struct BPlane {
  Vector3d B;
  double v_inf;
};
BPlane BPlaneOf(const Vector6d& x) {
  const Vector3d r = x.head<3>(), v = x.tail<3>();
  const Vector3d h = r.cross(v);
  const Vector3d e_vec = v.cross(h) / c::kGmMars - r.normalized();
  const double e = e_vec.norm();
  const Vector3d e_hat = e_vec / e, h_hat = h.normalized();
  const Vector3d s = e_hat / e + std::sqrt(1.0 - 1.0 / (e * e)) * h_hat.cross(e_hat);
  const double v_inf = std::sqrt(v.squaredNorm() - 2.0 * c::kGmMars / r.norm());
  return {h.norm() / v_inf * s.cross(h_hat), v_inf};
}
double PeriapsisFromBPlane(double b, double v_inf) {
  const double m = c::kGmMars / (v_inf * v_inf);
  return m * (std::sqrt(1.0 + b * b / (m * m)) - 1.0);
}

// Sun on: the periapsis-radius change over the 10 days from the final midcourse, against an
// independent first-order (Gauss variational) oracle. B and V_inf are two-body constants, so
// under the Sun's tidal acceleration a_S (written here, with the Sun from eraPlan94 called here,
// not the interpolating table)
//   dB/dt = (dB/dv) a_S,   dV_inf/dt = (v . a_S) / V_inf,
// integrated along the two-body reference (PropagateKepler, not RKF78) by composite Simpson over
// 2400 intervals (6 min); dB/dv by central differences of BPlaneOf (1e-6 km/s: truncation
// ~1e-12 relative). The perturbation is not small in r_p (the b-plane moves by a sizeable
// fraction of b ~ 8600 km over 10 days at 2.5e6 km), but it is linear in B, and r_p follows from
// (B, V_inf) exactly. Neglected: the second-order terms, a_S and dB/dv evaluated on the reference
// rather than the perturbed path. Their size: the path is displaced by up to |dB| ~ 1.4e4 km
// where a_S acts (r ~ 1e6 km), and a_S ~ r and dB/dv ~ (time to periapsis) change by ~ that
// displacement over r: ~1 % of |dB| (measured: 0.96 %, 131 km of 13655 km). Bound 2 % of |dB| in
// the B-plane and 1 % of dV_inf; the r_p prediction within (d r_p / d b) x the B bound (190 km of
// the 2586 km effect). A Sun 10 % off (gm, or the indirect term's share) moves B by 1365 km.
TEST(MarsDynamicsTest, SunChangesThePeriapsisRadiusAsFirstOrderTheoryPredicts) {
  const double tp = ArrivalTdb(), t10 = 10 * c::kSecondsPerDay;
  const auto table = std::make_shared<const SunFromMarsTable>(
      tp - t10 - c::kSecondsPerDay, tp + c::kSecondsPerDay, 0.25 * c::kSecondsPerDay);
  const transition::Propagator two = MarsPropagator(nullptr), sun = MarsPropagator(table);
  const Vector6d x_mc = two.Propagate(tp, Periapsis(), tp - t10);
  const Vector6d xa = sun.Propagate(tp - t10, x_mc, tp);
  const Vector6d xb = two.Propagate(tp - t10, x_mc, tp);
  const double drp = PeriapsisRadius(xa) - PeriapsisRadius(xb);
  RecordProperty("drp_km", std::to_string(drp));
  EXPECT_NEAR(PeriapsisRadius(xb), 4388.0, 1e-3);

  // The oracle.
  const BPlane ref = BPlaneOf(x_mc);
  const auto rates = [&](double tau) {
    const Vector6d x = PropagateKepler(x_mc, tau - (tp - t10), c::kGmMars);
    const Vector3d r = x.head<3>();
    const Vector3d rs = SunFromMarsByHand(tau);
    const Vector3d a =
        c::kGmSun * ((rs - r) / std::pow((rs - r).norm(), 3) - rs / std::pow(rs.norm(), 3));
    Eigen::Matrix<double, 4, 1> out;
    constexpr double kStep = 1e-6;  // km/s
    Vector3d db = Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      Vector6d e = Vector6d::Zero();
      e(3 + i) = kStep;
      db += (BPlaneOf(x + e).B - BPlaneOf(x - e).B) / (2 * kStep) * a(i);
    }
    out << db, x.tail<3>().dot(a) / BPlaneOf(x).v_inf;
    return out;
  };
  constexpr int kIntervals = 2400;  // even, for Simpson
  const double h = t10 / kIntervals;
  Eigen::Matrix<double, 4, 1> sum = rates(tp - t10) + rates(tp);
  for (int i = 1; i < kIntervals; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * rates(tp - t10 + i * h);
  sum *= h / 3.0;
  const Vector3d b_lin = ref.B + sum.head<3>();
  const double v_inf_lin = ref.v_inf + sum(3);
  const BPlane actual = BPlaneOf(xa);
  const double drp_linear = PeriapsisFromBPlane(b_lin.norm(), v_inf_lin) - PeriapsisRadius(xb);
  RecordProperty("drp_linear_km", std::to_string(drp_linear));
  std::printf("Sun: dr_p %.6f km, first order %.6f km; |dB| %.3f km, B miss %.3f km\n", drp,
              drp_linear, sum.head<3>().norm(), (actual.B - b_lin).norm());
  const double tol_b = 0.02 * sum.head<3>().norm();
  EXPECT_LT((actual.B - b_lin).norm(), tol_b);
  EXPECT_NEAR(actual.v_inf, v_inf_lin, 0.01 * std::abs(sum(3)) + 1e-9);
  const double drp_db = (PeriapsisFromBPlane(b_lin.norm() + 1.0, v_inf_lin) -
                         PeriapsisFromBPlane(b_lin.norm() - 1.0, v_inf_lin)) /
                        2.0;
  EXPECT_NEAR(drp, drp_linear, std::abs(drp_db) * tol_b);
  EXPECT_GT(std::abs(drp), 1.0);  // the Sun is not negligible at 2.5e6 km
}

}  // namespace
}  // namespace lincov::models
