// Sighting usability of the circumlunar plan (lincov/circumlunar PlanSightings with
// models/star_horizon SightingUsable): every planned sighting is within the sextant's window of
// star-horizon angles, at least min_sun_angle from the Sun, and on a sunlit limb. Oracle: the
// geometry rebuilt here from the vehicle, body, star and Sun positions, by another construction
// than MeasureStarHorizon's (the limb point as the tangent point whose outward normal is
// -sin(gamma) u_b + cos(gamma) w, the angle measured to it; the Sun direction taken from the
// body, not from the vehicle).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "lincov/circumlunar/circumlunar_analysis.h"
#include "lincov/circumlunar/circumlunar_config.h"
#include "models/constants.h"
#include "models/star_horizon.h"

namespace lincov {
namespace {

namespace c = lincov::constants;

const CircumlunarScenario& Scenario() {
  static const CircumlunarScenario s =
      BuildCircumlunarScenario(LoadCircumlunarConfig("configs/levine1963.yaml"));
  return s;
}

struct Geometry {
  double theta;      // star-horizon angle, rad
  double sun_angle;  // star to Sun, from the vehicle, rad
  double lit;        // cos of the angle between the limb normal and the body-to-Sun direction
};

Geometry Rebuild(const Vector3d& r, bool moon, double t, const Vector3d& star) {
  const auto& eph = *Scenario().dynamics.ephemeris;
  const Vector3d b = moon ? eph.State(models::Body::kMoon, t).r : Vector3d::Zero();
  const Vector3d sun = eph.State(models::Body::kSun, t).r;
  const double radius = moon ? c::kRadiusMoon : c::kRadiusEarth;
  const Vector3d d = b - r;
  const Vector3d u_b = d.normalized();
  const Vector3d w = (star - star.dot(u_b) * u_b).normalized();
  const double sin_g = radius / d.norm(), cos_g = std::sqrt(1.0 - sin_g * sin_g);
  const Vector3d normal = -sin_g * u_b + cos_g * w;  // outward, at the limb towards the star
  const Vector3d limb = b + radius * normal;
  Geometry g;
  g.theta = std::acos(std::clamp(star.dot((limb - r).normalized()), -1.0, 1.0));
  g.sun_angle = std::acos(std::clamp(star.dot((sun - r).normalized()), -1.0, 1.0));
  g.lit = normal.dot((sun - b).normalized());
  return g;
}

TEST(CircumlunarSightingPlan, EverySightingIsUsable) {
  const auto& s = Scenario();
  const auto& nav = s.config.navigation;
  const std::vector<Sighting> plan = PlanSightings(s, CircumlunarInitialCovariances(s));
  ASSERT_GT(plan.size(), 100u);
  const double lo = nav.min_star_horizon_deg * c::kDegToRad;
  const double hi = nav.max_star_horizon_deg * c::kDegToRad;
  const double sun_min = nav.min_sun_angle_deg * c::kDegToRad;
  // Tolerances: the star-horizon angle by two constructions agrees to rounding (1e-12 rad); the
  // lit test uses the Sun direction from the vehicle, this one from the body: they differ by at
  // most |r - b| / |r_sun| < 4e5 / 1.47e8 = 2.7e-3 rad.
  constexpr double kAngleTol = 1e-12, kLitTol = 2.7e-3;
  // Which rules bite among all (sighting time, star) pairs: each must refuse some, or the test
  // of the plan would be vacuous.
  int outside_window = 0, near_sun = 0, dark = 0;
  double t = s.reference.tli_time;
  Vector6d x = s.reference.tli_state;
  for (const Sighting& g : plan) {
    x = s.dynamics.propagator->Propagate(t, x, g.t);
    t = g.t;
    const Vector3d star = models::NavigationStars()[g.star].u_gcrs;
    const Geometry geo = Rebuild(x.head<3>(), g.moon, g.t, star);
    EXPECT_GE(geo.theta, lo - kAngleTol) << g.t;
    EXPECT_LE(geo.theta, hi + kAngleTol) << g.t;
    EXPECT_GE(geo.sun_angle, sun_min - kAngleTol) << g.t;
    EXPECT_GT(geo.lit, -kLitTol) << g.t;
    // The implementation's own angle agrees with the rebuilt one.
    const models::StarHorizonMeasurement m = MeasureSighting(s, g, x);
    EXPECT_NEAR(m.theta, geo.theta, 1e-9) << g.t;
    for (const auto& other : models::NavigationStars()) {
      const Geometry o = Rebuild(x.head<3>(), g.moon, g.t, other.u_gcrs);
      outside_window += (o.theta < lo || o.theta > hi) ? 1 : 0;
      near_sun += o.sun_angle < sun_min ? 1 : 0;
      dark += o.lit < -kLitTol ? 1 : 0;
    }
  }
  EXPECT_GT(outside_window, 0);
  EXPECT_GT(near_sun, 0);
  EXPECT_GT(dark, 0);
  RecordProperty("refused_window", outside_window);
  RecordProperty("refused_sun", near_sun);
  RecordProperty("refused_dark", dark);
}

}  // namespace
}  // namespace lincov
