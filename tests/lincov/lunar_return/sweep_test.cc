// Trade studies: --vary parsing (lists, ranges, errors), the grid order, a sweep point equals a
// direct run with the same overrides (an independent path through LoadScenarioConfig,
// BuildLunarReturn, RunLunarReturn), results independent of the thread count, and bad points
// refused before anything runs.
#include "lincov/lunar_return/sweep.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lincov/lunar_return/config_loader.h"
#include "lincov/lunar_return/lunar_return.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "models/constants.h"

namespace lincov {
namespace {

constexpr char kConfig[] = "configs/mclean1966.yaml";
/// A small entry-phase Monte Carlo keeps each point fast; the tests compare, not estimate.
const std::vector<std::string> kFast = {"entry.samples=50"};

TEST(ParseVary, ListOfValues) {
  const VarySpec v = ParseVary("errors.cutoff_sigma_mps=0.05, 0.1,0.2");
  EXPECT_EQ(v.key, "errors.cutoff_sigma_mps");
  EXPECT_EQ(v.values, (std::vector<std::string>{"0.05", "0.1", "0.2"}));
  EXPECT_TRUE(v.numeric);
  const VarySpec w = ParseVary("guidance.fls_w_update=c4,c5");
  EXPECT_FALSE(w.numeric);
  // An ISO epoch has colons but is one value, not a range.
  const VarySpec e = ParseVary("reference.epoch_utc=1969-07-22T05:00:00");
  EXPECT_EQ(e.values, (std::vector<std::string>{"1969-07-22T05:00:00"}));
}

TEST(ParseVary, RangeIncludesStopDespiteRounding) {
  EXPECT_EQ(ParseVary("schedule.corrections[2].time_h=45:53:2").values,
            (std::vector<std::string>{"45", "47", "49", "51", "53"}));
  // 0.1 is not exact in binary; 3 * 0.1 = 0.30000000000000004 must still print as 0.3 and the
  // stop 0.3 must be included.
  EXPECT_EQ(ParseVary("errors.cutoff_sigma_mps=0:0.3:0.1").values,
            (std::vector<std::string>{"0", "0.1", "0.2", "0.3"}));
}

TEST(ParseVary, BadSyntaxIsAConfigErrorNamingTheVary) {
  for (const char* bad : {"errors.cutoff_sigma_mps", "=1,2",
                          "errors.cutoff_sigma_mps=", "errors.cutoff_sigma_mps=1:0:1",
                          "errors.cutoff_sigma_mps=0:1:0", "errors.cutoff_sigma_mps=0:1e9:1",
                          "errors..cutoff=1", "errors.cutoff_sigma_mps=1,,2"}) {
    try {
      ParseVary(bad);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("--vary"), std::string::npos) << e.what();
    }
  }
}

TEST(SweepGrid, CartesianProductFirstSlowest) {
  const auto grid = SweepGrid({ParseVary("a=1,2"), ParseVary("b=x,y,z")});
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_EQ(grid[0].overrides, (std::vector<std::string>{"a=1", "b=x"}));
  EXPECT_EQ(grid[2].overrides, (std::vector<std::string>{"a=1", "b=z"}));
  EXPECT_EQ(grid[3].overrides, (std::vector<std::string>{"a=2", "b=x"}));
  EXPECT_THROW(SweepGrid({ParseVary("a=0:99:1"), ParseVary("b=0:199:1")}), ConfigError);
}

// Issue 14: the sweep varies the geometry; each point re-targets, lands at the requested phi
// (1e-8 rad: the targeting's residual, ~0.06 m) and reports the longitude it solved for: that of
// a direct build of the same point (exact: the same deterministic targeting).
TEST(RunSweep, EntryRangeAngleIsVariedAndTheSolvedSiteReported) {
  const SweepResults a =
      RunSweep(kConfig, kFast, {ParseVary("reference.entry_range_angle_rad=0.9,1.1")}, {});
  ASSERT_EQ(a.points.size(), 2u);
  for (const SweepPointResult& p : a.points) ASSERT_TRUE(p.error.empty()) << p.error;
  EXPECT_NEAR(a.points[0].entry_range_angle_rad, 0.9, 1e-8);
  EXPECT_NEAR(a.points[1].entry_range_angle_rad, 1.1, 1e-8);
  std::vector<std::string> ov = kFast;
  ov.push_back("reference.entry_range_angle_rad=1.1");
  const LunarReturnScenario sc = BuildLunarReturn(LoadScenarioConfig(kConfig, ov));
  EXPECT_EQ(a.points[1].landing_longitude_deg,
            sc.reference.landing_longitude_rad * constants::kRadToDeg);
  // Over 0.2 rad of phi at 25 deg N the site moves by tens of degrees of longitude.
  EXPECT_GT(std::abs(a.points[1].landing_longitude_deg - a.points[0].landing_longitude_deg), 10.0);
}

TEST(RunSweep, PointEqualsADirectRunAndThreadsDoNotMatter) {
  const std::vector<VarySpec> vary = {ParseVary("errors.cutoff_sigma_mps=0.05,0.1")};
  SweepOptions one;
  one.threads = 1;
  SweepOptions two = one;
  two.threads = 2;
  const SweepResults a = RunSweep(kConfig, kFast, vary, one);
  const SweepResults b = RunSweep(kConfig, kFast, vary, two);
  EXPECT_EQ(a.case_id, "1b");
  ASSERT_EQ(a.points.size(), 2u);
  EXPECT_EQ(SweepJson(a), SweepJson(b));

  // Point 2 is the shipped config with cutoff 0.1 m/s: the same numbers as a direct run.
  std::vector<std::string> ov = kFast;
  ov.push_back("errors.cutoff_sigma_mps=0.1");
  const LunarReturnScenario sc = BuildLunarReturn(LoadScenarioConfig(kConfig, ov));
  const LunarReturnResults direct = RunLunarReturn(sc, 1);
  ASSERT_EQ(a.points[1].cases.size(), direct.cases.size());
  for (std::size_t i = 0; i < direct.cases.size(); ++i) {
    EXPECT_EQ(a.points[1].cases[i].fta_total_rms_mps, direct.cases[i].fta.total_rms_mps);
    EXPECT_EQ(a.points[1].cases[i].fls_total_rms_mps, direct.cases[i].fls.total_rms_mps);
    EXPECT_EQ(a.points[1].cases[i].fls_perigee_altitude_rms_km,
              direct.cases[i].fls.entry.perigee_altitude_rms_km);
  }
  // A smaller engine cut-off error needs smaller corrections in the mechanization cases (001 App.
  // B: S grows with the cut-off sigma), here 1b FLS total. Deterministic linear result.
  const auto& lo = a.points[0].cases[3];
  const auto& hi = a.points[1].cases[3];
  ASSERT_EQ(lo.id, "1b");
  EXPECT_LT(lo.fls_total_rms_mps, hi.fls_total_rms_mps);

  // Tables and figures: one row per point; three figures against the numeric key.
  EXPECT_EQ(SweepDetailTable(a).rows.size(), 2u);
  EXPECT_EQ(SweepTotalsTable(a).columns.size(), 1u + 2u * direct.cases.size());
  const auto figs = SweepFigures(a);
  ASSERT_EQ(figs.size(), 3u);
  EXPECT_EQ(figs[0].series.size(), 2u);  // FTA and FLS
  EXPECT_EQ(figs[0].series[0].x, (std::vector<double>{0.05, 0.1}));
}

// Which sweeps target the reference once: only keys of the sections read after targeting. A
// one-line bug that lets a reference or dynamics key through (or matches on a prefix such as
// "reference_x") fails here; one that shares wrongly fails the next test.
TEST(SweepSharesReference, OnlyKeysReadAfterTargeting) {
  EXPECT_TRUE(SweepSharesReference({ParseVary("schedule.corrections[2].time_h=41:49:2")}));
  EXPECT_TRUE(SweepSharesReference(
      {ParseVary("errors.cutoff_sigma_mps=0.05,0.1"), ParseVary("entry.samples=50,100")}));
  EXPECT_FALSE(SweepSharesReference({ParseVary("reference.tei_to_entry_h=57,58")}));
  EXPECT_FALSE(SweepSharesReference({ParseVary("dynamics.rel_tol=1e-12,1e-11")}));
  EXPECT_FALSE(SweepSharesReference(
      {ParseVary("errors.cutoff_sigma_mps=0.05,0.1"), ParseVary("dynamics.abs_tol=1e-12")}));
  EXPECT_FALSE(SweepSharesReference({ParseVary("schedules.x=1,2")}));  // not a known section
}

// A schedule-key sweep (the README example's key) targets once and shares the reference: every
// point, including the first, has bit for bit the numbers of a direct, unshared run with the same
// overrides (LoadScenarioConfig, BuildLunarReturn with its own targeting, RunLunarReturn).
TEST(RunSweep, SharedReferenceGivesTheDirectRunsBitForBit) {
  const std::vector<VarySpec> vary = {ParseVary("schedule.corrections[2].time_h=45:47:2")};
  ASSERT_TRUE(SweepSharesReference(vary));
  SweepOptions opt;
  opt.threads = 2;
  const SweepResults a = RunSweep(kConfig, kFast, vary, opt);
  ASSERT_EQ(a.points.size(), 2u);
  for (std::size_t p = 0; p < a.points.size(); ++p) {
    std::vector<std::string> ov = kFast;
    ov.push_back(a.points[p].point.overrides.front());
    const LunarReturnResults direct =
        RunLunarReturn(BuildLunarReturn(LoadScenarioConfig(kConfig, ov)), 1);
    ASSERT_EQ(a.points[p].cases.size(), direct.cases.size());
    for (std::size_t i = 0; i < direct.cases.size(); ++i) {
      const SweepCaseSummary& s = a.points[p].cases[i];
      const CaseResult& d = direct.cases[i];
      EXPECT_EQ(s.fta_total_rms_mps, d.fta.total_rms_mps) << p << " " << d.config.id;
      EXPECT_EQ(s.fls_total_rms_mps, d.fls.total_rms_mps) << p << " " << d.config.id;
      EXPECT_EQ(s.fta_final_rms_mps, d.fta.corrections_rms_mps.back()) << p;
      EXPECT_EQ(s.fls_perigee_altitude_rms_km, d.fls.entry.perigee_altitude_rms_km) << p;
    }
  }
}

TEST(RunSweep, InvalidPointsAreRefusedNamingTheKey) {
  SweepOptions opt;
  for (const char* bad : {"errors.no_such_key=1,2", "errors.cutoff_sigma_mps=0.1,abc",
                          "errors.cutoff_sigma_mps=0.1,-1"}) {
    try {
      RunSweep(kConfig, kFast, {ParseVary(bad)}, opt);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("--vary"), std::string::npos) << what;
      const std::string key = std::string(bad).substr(0, std::string(bad).find('='));
      EXPECT_NE(what.find(key.substr(key.find('.') + 1)), std::string::npos) << what;
    }
  }
  opt.case_id = "9z";
  EXPECT_THROW(RunSweep(kConfig, kFast, {ParseVary("errors.cutoff_sigma_mps=0.1")}, opt),
               ConfigError);
}

TEST(RunSweep, CancelStopsBetweenPoints) {
  std::atomic<bool> cancel{true};
  SweepOptions opt;
  opt.cancel = &cancel;
  EXPECT_THROW(RunSweep(kConfig, kFast, {ParseVary("errors.cutoff_sigma_mps=0.05,0.1")}, opt),
               Interrupted);
}

}  // namespace
}  // namespace lincov
