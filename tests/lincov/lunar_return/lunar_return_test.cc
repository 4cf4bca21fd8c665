#include "lincov/lunar_return/lunar_return.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "lincov/lunar_return/lunar_return_run.h"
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
  EXPECT_LT(r.ceres_final_cost, 1e-6);  // the targeting's convergence criterion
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

// --- Geometry as input (issue 14): latitude + entry range angle, the targeting solves for the
// site's longitude. ---

/// The Apollo-11-site config with the geometry given as its own phi instead of the longitude.
ScenarioConfig GeometryGiven(double latitude_deg, double phi_rad,
                             std::vector<std::string> extra = {}) {
  std::vector<std::string> o = {"reference.landing_longitude_deg=null",
                                fmt::format("reference.landing_latitude_deg={:.17g}", latitude_deg),
                                fmt::format("reference.entry_range_angle_rad={:.17g}", phi_rad)};
  o.insert(o.end(), extra.begin(), extra.end());
  return LoadScenarioConfig("configs/mclean1966_apollo11_site.yaml", o);
}

// Round trip (issue 14 acceptance): phi of the site-given run, fed back with the latitude, gives
// the same longitude within 0.01 deg and the same Table II within 0.1 % (both bounds are the
// issue's; the targeting meets its residuals to ~1e-5 km, i.e. ~1e-7 deg, so a longitude taken
// at the wrong time (t_E instead of t_L: 0.25 deg/min x 17 min) or phi of the wrong branch
// fails by degrees).
TEST(LunarReturnGeometry, EntryRangeAngleRoundTripsTheSite) {
  const LunarReturnScenario& site = lincov::testing::Apollo11SiteScenario();
  const ScenarioConfig cfg = GeometryGiven(site.config.reference.landing_latitude_deg,
                                           site.reference.entry_range_angle, {"entry.samples=2"});
  const LunarReturnScenario back = BuildLunarReturn(cfg);
  EXPECT_NEAR(back.reference.landing_longitude_rad * c::kRadToDeg,
              *site.config.reference.landing_longitude_deg, 0.01);
  // The solved site is the scenario's site (every report shows it).
  EXPECT_DOUBLE_EQ(back.spec.site.east_longitude_rad, back.reference.landing_longitude_rad);
  EXPECT_NEAR(back.reference.tei_time, site.reference.tei_time, 60.0);
  ScenarioConfig site_cfg = site.config;
  site_cfg.entry.samples = 2;
  const LunarReturnResults a = RunLunarReturn(BuildLunarReturn(site_cfg), 2);
  const LunarReturnResults b = RunLunarReturn(back, 2);
  ASSERT_EQ(a.cases.size(), b.cases.size());
  for (std::size_t i = 0; i < a.cases.size(); ++i) {
    for (bool fls : {false, true}) {
      const LawResult& la = fls ? a.cases[i].fls : a.cases[i].fta;
      const LawResult& lb = fls ? b.cases[i].fls : b.cases[i].fta;
      ASSERT_EQ(la.corrections_rms_mps.size(), lb.corrections_rms_mps.size());
      for (std::size_t k = 0; k < la.corrections_rms_mps.size(); ++k) {
        EXPECT_NEAR(lb.corrections_rms_mps[k], la.corrections_rms_mps[k],
                    1e-3 * la.corrections_rms_mps[k])
            << a.cases[i].config.id << (fls ? " FLS " : " FTA ") << k + 1;
      }
    }
  }
}

// Issue 14: latitude 0 resolves for the lunar return on some TEI date in the window (the issue
// measured TEI 1969-07-21T05:22, phi 0.189 with the site given; here the geometry is given
// with that phi) and lands on the equator at that phi.
TEST(LunarReturnGeometry, LatitudeZeroResolves) {
  const LunarReturnScenario s = BuildLunarReturn(
      GeometryGiven(0.0, 0.189, {"reference.epoch_search_window_days=2", "entry.samples=2"}));
  EXPECT_NEAR(s.reference.entry_range_angle, 0.189, 1e-8);
  EXPECT_NEAR(s.spec.site.geodetic_latitude_rad, 0.0, 1e-12);
  EXPECT_NEAR(s.reference.landing_declination, 0.0, 1e-6);
  EXPECT_LT(s.reference.ceres_final_cost, 1e-6);  // the targeting's convergence criterion
}

// Latitude -30 is outside the band the return plane reaches (issue 14: +-28.7 deg): refused as
// bad input (std::invalid_argument: exit status 2) in one line naming the keys, the band and
// what to change.
TEST(LunarReturnGeometry, UnreachableLatitudeIsRefusedWithTheBandAndTheKeys) {
  const ScenarioConfig cfg = GeometryGiven(-30.0, 0.6);
  try {
    (void)BuildLunarReturn(cfg);
    FAIL() << "latitude -30 deg targeted";
  } catch (const transition::UnreachableGeometry& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    for (const char* key : {"reference.landing_latitude_deg", "reference.entry_range_angle_rad",
                            "reference.epoch_search_window_days", "\u00b1"}) {
      EXPECT_NE(m.find(key), std::string::npos) << key << " in: " << m;
    }
    EXPECT_GT(e.reachable_latitude_deg(), 18.0);  // the Moon's declination range in 1969
    EXPECT_LT(e.reachable_latitude_deg(), 30.0);
  }
}

// A phi the plane does not reach at the latitude within the window: the message gives the
// reachable range of reference.entry_range_angle_rad.
TEST(LunarReturnGeometry, UnreachableEntryRangeAngleNamesTheRange) {
  try {
    (void)BuildLunarReturn(GeometryGiven(25.0, 0.2));
    FAIL() << "phi 0.2 at 25 deg targeted";
  } catch (const transition::UnreachableGeometry& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("set reference.entry_range_angle_rad to a value in a range above"),
              std::string::npos)
        << m;
    EXPECT_TRUE(std::isfinite(e.angle_min_rad())) << m;
    EXPECT_TRUE(0.2 < e.angle_min_rad() || 0.2 > e.angle_max_rad()) << m;
  }
}

}  // namespace
}  // namespace lincov
