// The geometry section of the report (lincov/geometry_study.h) on the shipped default.
#include "lincov/lunar_return/geometry_study.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lincov/lunar_return/lunar_return_run.h"
#include "models/constants.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
using lincov::testing::ShippedScenario;

// The reachable range is that of the reference's own branch: it contains the reference's phi
// (the root at its own epoch is its phi by construction) and lies within the targeting's
// (0.05, 1.5) rad. On the Apollo-11 site too (phi 0.439).
TEST(GeometryStudy, ReachableRangeContainsTheReferencePhi) {
  for (const LunarReturnScenario* s : {&ShippedScenario(), &testing::Apollo11SiteScenario()}) {
    const PhiRange r = ReachablePhiRange(*s);
    EXPECT_LT(r.lo, s->reference.entry_range_angle);
    EXPECT_GT(r.hi, s->reference.entry_range_angle);
    EXPECT_GE(r.lo, 0.05);
    EXPECT_LE(r.hi, 1.5);
    EXPECT_GT(r.hi - r.lo, 0.1);  // a day of epochs sweeps the plane by ~13 deg
  }
}

// Every geometry is re-targeted at the requested phi and the config's latitude; at the point
// nearest the default's phi the ratios agree with the full run's (the same engine on a
// reference a few hundredths of a radian away: 1a measured 0.544 at 0.995 vs 0.54 at 1.008,
// so 0.03 covers the slope, ~0.4 per rad, and would fail on a swapped FTA/FLS (ratio ~1.8)).
TEST(GeometryStudy, PointsAreRetargetedAndAgreeWithTheRun) {
  const LunarReturnScenario& s = ShippedScenario();
  const GeometryStudy g = RunGeometryStudy(s, 2);
  ASSERT_EQ(g.points.size(), 10u);  // report.geometry_points defaults to 10 (issue 14: 8-12)
  EXPECT_NEAR(g.latitude_deg, 25.0, 1e-9);
  ScenarioConfig cfg = s.config;
  cfg.entry.samples = 2;
  const LunarReturnResults run = RunLunarReturn(BuildLunarReturn(cfg), 2);
  const GeometryPoint* nearest = nullptr;
  for (const GeometryPoint& p : g.points) {
    ASSERT_TRUE(p.error.empty()) << p.phi_rad << ": " << p.error;
    EXPECT_GE(p.phi_rad, g.range.lo);
    EXPECT_LE(p.phi_rad, g.range.hi);
    ASSERT_EQ(p.cases.size(), GeometryStudyCases().size());
    for (const GeometryCase& gc : p.cases) {
      EXPECT_NEAR(gc.fls_to_fta_total_ratio, gc.fls_total_rms_mps / gc.fta_total_rms_mps, 1e-12);
      EXPECT_GT(gc.fta_perigee_altitude_rms_km_linear, 0.0);
    }
    if (nearest == nullptr || std::abs(p.phi_rad - s.reference.entry_range_angle) <
                                  std::abs(nearest->phi_rad - s.reference.entry_range_angle)) {
      nearest = &p;
    }
  }
  ASSERT_NE(nearest, nullptr);
  for (const GeometryCase& gc : nearest->cases) {
    for (const CaseResult& cr : run.cases) {
      if (cr.config.id != gc.id) continue;
      EXPECT_NEAR(gc.fls_to_fta_total_ratio, cr.fls_to_fta_total_ratio, 0.03) << gc.id;
      // Linear perigee-altitude error: Table IV's linear column, same J W J^T (5 %).
      EXPECT_NEAR(gc.fls_perigee_altitude_rms_km_linear,
                  cr.fls.entry.perigee_altitude_rms_km_linear,
                  0.05 * cr.fls.entry.perigee_altitude_rms_km_linear)
          << gc.id;
    }
  }
}

}  // namespace
}  // namespace lincov
