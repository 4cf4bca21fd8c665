#include "lincov/lunar_return/lunar_return.h"

#include <gtest/gtest.h>

#include "models/constants.h"
#include "models/landing.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
using lincov::testing::ShippedScenario;

// Issue 2 acceptance: the targeted reference meets its constraints.
TEST(LunarReturn, ReferenceMeetsItsConstraints) {
  const LunarReturnScenario& s = ShippedScenario();
  const auto& r = s.reference;
  EXPECT_NEAR(r.pericynthion_altitude_km, 110.0, 0.1);
  EXPECT_NEAR(r.entry_time - r.tei_time, 57.6 * c::kSecondsPerHour, 1.0);
  EXPECT_NEAR(r.entry_state.head<3>().norm(), c::kEntryRadius, 1e-3);
  EXPECT_LT(r.entry_state.head<3>().dot(r.entry_state.tail<3>()), 0.0);  // inbound
  EXPECT_NEAR(r.perigee_radius_km, c::kRadiusEarth + 38.0, 0.01);
  // Evaluated with the one landing model at entry: zero crossrange, the reference's phi, t_L.
  const models::LandingConditions lc =
      models::EvaluateLanding(r.entry_time, r.entry_state, *s.dynamics.earth, s.spec.site);
  EXPECT_NEAR(lc.crossrange_km, 0.0, 1e-3);
  EXPECT_NEAR(lc.entry_range_angle, r.entry_range_angle, 1e-8);  // 1e-8 rad = 0.06 m
  EXPECT_NEAR(lc.landing_time, r.landing_time, 1e-3);
  // Entry to perigee from the conic: ~13 deg and ~133 s on a 38 km return (DESIGN.md).
  EXPECT_NEAR(r.perigee_time - r.entry_time, 133.0, 5.0);
  EXPECT_LT(r.ceres_final_cost, 1e-8);
}

// The arrival map reproduces the integrated reference perigee (the linearisation point), to
// the third-body perturbation over the 133 s from entry to perigee (~1e-4 km).
TEST(LunarReturn, ArrivalMapAtReferenceIsTheReferencePerigee) {
  const LunarReturnScenario& s = ShippedScenario();
  const Vector6d x = models::ArrivalMap<double>(s.zeta_ref, s.arrival);
  EXPECT_LT((x.head<3>() - s.reference.perigee_state.head<3>()).norm(), 1e-3);
  EXPECT_LT((x.tail<3>() - s.reference.perigee_state.tail<3>()).norm(), 1e-6);
}

// Schedule of seed 001 (DESIGN.md): 34 observations, corrections at 5.5, 33, 49 h.
TEST(LunarReturn, ScheduleAndObservationGeometry) {
  const LunarReturnScenario& s = ShippedScenario();
  EXPECT_EQ(s.measurements.size(), 34u);
  EXPECT_EQ(CountCorrections(s.events), 3);
  // Early observations see the Moon (larger from 0.5 h after TEI), late ones the Earth.
  EXPECT_EQ(s.observed_bodies.front(), models::BodyChoice::kMoon);
  EXPECT_EQ(s.observed_bodies.back(), models::BodyChoice::kEarth);
  // Correction 3 is about 8.6 h before entry.
  EXPECT_NEAR(s.HoursAfterTei(s.reference.entry_time) - 49.0, 8.6, 1e-6);
}

TEST(LunarReturn, InjectionCovariances) {
  const LunarReturnScenario& s = ShippedScenario();
  CaseConfig spherical{"x", 100.0, true, InjectionKind::kSpherical};
  const Matrix6d m = s.InjectionCovariance(spherical);
  const double pos = m.topLeftCorner<3, 3>().trace();
  const double vel = m.bottomRightCorner<3, 3>().trace();
  EXPECT_NEAR(pos, 300.0, 1e-12);  // 100 x 3 km^2
  EXPECT_NEAR(vel, 3e-4, 1e-18);   // 100 x 3 m^2/s^2
}

}  // namespace
}  // namespace lincov
