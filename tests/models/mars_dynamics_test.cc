#include "models/mars_dynamics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>

#include "models/constants.h"
#include "models/kepler.h"
#include "models/time_scales.h"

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

// The third-body acceleration against the gradient of the tidal potential
// U = gm (1/|r_b - r| - r . r_b / |r_b|^3) by central differences (independent formula).
TEST(MarsDynamicsTest, ThirdBodyAccelerationIsTheGradientOfTheTidalPotential) {
  const Vector3d rb(1.5e8, -1.2e8, 4.0e7);
  auto u = [&](const Vector3d& r) {
    return c::kGmSun * (1.0 / (rb - r).norm() - r.dot(rb) / std::pow(rb.norm(), 3));
  };
  for (const Vector3d& r : {Vector3d(5.7e5, 1e4, -2e3), Vector3d(-2e6, 3e5, 1e6)}) {
    const Vector3d a = ThirdBodyAcceleration(r, rb, c::kGmSun);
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
}

TEST(MarsDynamicsTest, TwoBodyPropagationMatchesKepler) {
  const MarsApproachDynamics dyn(c::kGmMars, nullptr);
  const Vector6d xp = Periapsis();
  const double t10 = 10 * c::kSecondsPerDay;
  const Vector6d x = dyn.Propagate(0.0, xp, -t10, 1e-12, 1e-9);
  const Vector6d xk = PropagateKepler(xp, -t10, c::kGmMars);
  // 1e-12 relative per step over ~1e2 steps at 2.5e6 km: ~1e-3 km; 0.1 km is generous.
  EXPECT_LT((x - xk).head<3>().norm(), 0.1);
}

// Sun on: the periapsis-radius change over the 10 days from the final midcourse is finite and
// small compared with the approach geometry. Estimate: the tidal acceleration ~ 2 mu_S r / d^3
// with r ~ V_inf t gives a velocity change mu_S V_inf T^2 / d^3 ~ 30 m/s and a b-plane shift
// ~ mu_S V_inf T^3 / (3 d^3) ~ 9000 km over T = 10 days at d = 1.4 AU: an upper bound; the shift
// along the (in-plane) direction that changes r_p is less.
TEST(MarsDynamicsTest, SunChangesThePeriapsisRadiusFinitelyOver10Days) {
  const double tp = ArrivalTdb(), t10 = 10 * c::kSecondsPerDay;
  const auto table = std::make_shared<const SunFromMarsTable>(
      tp - t10 - c::kSecondsPerDay, tp + c::kSecondsPerDay, 0.25 * c::kSecondsPerDay);
  const MarsApproachDynamics two(c::kGmMars, nullptr), sun(c::kGmMars, table);
  const Vector6d x_mc = two.Propagate(tp, Periapsis(), tp - t10, 1e-12, 1e-9);
  const Vector6d xa = sun.Propagate(tp - t10, x_mc, tp, 1e-12, 1e-9);
  const Vector6d xb = two.Propagate(tp - t10, x_mc, tp, 1e-12, 1e-9);
  const double drp = PeriapsisRadius(xa) - PeriapsisRadius(xb);
  RecordProperty("drp_km", std::to_string(drp));
  EXPECT_TRUE(std::isfinite(drp));
  EXPECT_GT(std::abs(drp), 1.0);     // the Sun is not negligible at 2.5e6 km from Mars
  EXPECT_LT(std::abs(drp), 9000.0);  // the upper bound above
  EXPECT_NEAR(PeriapsisRadius(xb), 4388.0, 1e-3);
}

}  // namespace
}  // namespace lincov::models
