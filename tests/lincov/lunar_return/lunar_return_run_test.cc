#include "lincov/lunar_return/lunar_return_run.h"

#include <gtest/gtest.h>

#include <utility>

#include <cmath>
#include <map>
#include <stdexcept>

#include "tests/baseline.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"

namespace lincov {
namespace {

using lincov::testing::ShippedScenario;

const LunarReturnResults& Results() {
  static const LunarReturnResults r = RunLunarReturn(ShippedScenario(), 2);
  return r;
}

const CaseResult& Case(const std::string& id) {
  for (const CaseResult& c : Results().cases) {
    if (c.config.id == id) return c;
  }
  throw std::runtime_error("no case " + id);
}

// Seed 001 Table II, cases 1a and 3a: the first correction grows ~ sqrt(k_sigma) = 10 (Table II
// gives 14.61/1.37 = 10.7 for FTA). It is linear in the injection covariance but for the part
// due to estimation errors at the correction, which grows less (Figure 1): between 9 and 10.7.
TEST(LunarReturnRun, FirstCorrectionGrowsAsSqrtKSigma) {
  for (const char* law : {"fta", "fls"}) {
    const LawResult& a1 = law == std::string("fta") ? Case("1a").fta : Case("1a").fls;
    const LawResult& a3 = law == std::string("fta") ? Case("3a").fta : Case("3a").fls;
    const double ratio = a3.corrections_rms_mps[0] / a1.corrections_rms_mps[0];
    EXPECT_GT(ratio, 9.0) << law;
    EXPECT_LT(ratio, 10.7) << law;
  }
}

// Table II: later corrections change by less than 2x over k_sigma 1 -> 100 (FTA 1.08 -> 1.64 and
// 0.72 -> 0.84 in 1a -> 3a): the first correction removes the injection errors.
TEST(LunarReturnRun, LaterCorrectionsChangeLittleWithKSigma) {
  for (const char* id : {"3a", "3b"}) {
    const CaseResult& hi = Case(id);
    const CaseResult& lo = Case(id == std::string("3a") ? "1a" : "1b");
    for (std::size_t n = 1; n < 3; ++n) {
      EXPECT_LT(hi.fta.corrections_rms_mps[n] / lo.fta.corrections_rms_mps[n], 2.0) << id << n;
      EXPECT_LT(hi.fls.corrections_rms_mps[n] / lo.fls.corrections_rms_mps[n], 2.0) << id << n;
    }
  }
}

// Table VII/VI: the first correction's share of the FLS landing-time and entry-range adjustments
// is linear in the injection covariance: exactly sqrt(10) per step of k_sigma (to rounding).
TEST(LunarReturnRun, FirstCorrectionAdjustmentIsLinearInInjection) {
  const double r21 = *Case("2a").fls.first_correction_landing_time_adjustment_rms_s /
                     *Case("1a").fls.first_correction_landing_time_adjustment_rms_s;
  const double r31 = *Case("3a").fls.first_correction_entry_range_adjustment_rms_km /
                     *Case("1a").fls.first_correction_entry_range_adjustment_rms_km;
  EXPECT_NEAR(r21, std::sqrt(10.0), 1e-9);
  EXPECT_NEAR(r31, 10.0, 1e-9);
}

// Figure 1: just before correction 1 (observation 10) the RMS position estimation error of 3a is
// well below sqrt(100) = 10 times that of 1a (seed: about 1.33); it falls further later.
TEST(LunarReturnRun, Figure1RatioIsWellBelowTen) {
  const auto& f = Results().figure1;
  ASSERT_EQ(f.size(), 34u);
  EXPECT_EQ(f[9].obs_index, 10);
  EXPECT_GT(f[9].ratio_3a_over_1a, 1.0);
  EXPECT_LT(f[9].ratio_3a_over_1a, 3.0);
  EXPECT_LT(f.back().ratio_3a_over_1a, f.front().ratio_3a_over_1a);
}

// Mechanization errors only add to the corrections (Table II, a vs b rows), and FLS requires
// less corrective velocity than FTA (the seed's central finding, Table II). (The totals' sum and
// ratio are pinned, with every other Table II number, by DeterministicTablesMatchBaseline.)
TEST(LunarReturnRun, MechanizationErrorsAddAndFlsNeedsLess) {
  for (const char* pair : {"1", "2", "3"}) {
    const CaseResult& a = Case(std::string(pair) + "a");
    const CaseResult& b = Case(std::string(pair) + "b");
    for (std::size_t n = 0; n < 3; ++n) {
      EXPECT_GE(b.fta.corrections_rms_mps[n], a.fta.corrections_rms_mps[n]);
      EXPECT_GE(b.fls.corrections_rms_mps[n], a.fls.corrections_rms_mps[n]);
    }
  }
  for (const CaseResult& c : Results().cases) {
    EXPECT_LT(c.fls.total_rms_mps, c.fta.total_rms_mps) << c.config.id;
  }
}

// The deterministic linear tables, pinned: Table II (every case, both laws, each correction, the
// total and the FLS/FTA ratio), the FLS (C13) adjustments, and the linearized values of
// Tables IV-VII (J W J^T from the law's W after the final correction; not the App. D Monte Carlo,
// whose sampling is tested in entry_phase_test). Baseline: tests/data/baselines/
// lunar_return_tables.json; regenerate when a change is meant with
//   scripts/update_baselines.sh
// (which runs the baseline tests from the source root with LINCOV_UPDATE_BASELINES=1).
// Tolerance 1e-8 relative: for one binary and config the numbers are deterministic (threads do
// not change them: ThreadCountDoesNotChangeResults); 1e-8 allows for the last-digit differences
// of another build of the same code. Measured noise of the targeting (Ceres convergence and the
// integrator's tolerance-limited error): re-targeting from a TEI epoch guess moved by 10 min
// (--set reference.epoch_utc=1969-07-22T05:10:00) moves Table II by <= 6.6e-8 relative, the
// linear Tables IV-V by <= 9e-9 and the FLS first-correction adjustments by <= 1.9e-6; so any
// change of the targeting's start or tolerances, or a platform whose rounding sends the solver
// along another path, is a meant change here: regenerate and review. A 1 % change of any input
// moves these numbers by > 1e-4.
TEST(LunarReturnRun, DeterministicTablesMatchBaseline) {
  lincov::testing::BaselineValues v;
  const auto put_law = [&v](const std::string& prefix, const LawResult& r) {
    for (std::size_t n = 0; n < r.corrections_rms_mps.size(); ++n) {
      v[prefix + "correction_" + std::to_string(n + 1) + "_rms_mps"] = r.corrections_rms_mps[n];
    }
    v[prefix + "total_rms_mps"] = r.total_rms_mps;
    const EntryTables& e = r.entry;
    v[prefix + "perigee_altitude_rms_km_linear"] = e.perigee_altitude_rms_km_linear;
    v[prefix + "crossrange_rms_km_linear"] = e.crossrange_rms_km_linear;
    v[prefix + "entry_range_deviation_rms_km_linear"] = e.entry_range_deviation_rms_km_linear;
    v[prefix + "entry_range_total_rms_km_linear"] = e.entry_range_total_rms_km_linear;
    v[prefix + "landing_time_deviation_rms_s_linear"] = e.landing_time_deviation_rms_s_linear;
    v[prefix + "landing_time_total_rms_s_linear"] = e.landing_time_total_rms_s_linear;
    const auto put_opt = [&](const char* key, const std::optional<double>& x) {
      if (x) v[prefix + key] = *x;
    };
    put_opt("entry_range_adjustment_rms_km", r.entry_range_adjustment_rms_km);
    put_opt("landing_time_adjustment_rms_s", r.landing_time_adjustment_rms_s);
    put_opt("first_correction_entry_range_adjustment_rms_km",
            r.first_correction_entry_range_adjustment_rms_km);
    put_opt("first_correction_landing_time_adjustment_rms_s",
            r.first_correction_landing_time_adjustment_rms_s);
  };
  for (const CaseResult& c : Results().cases) {
    put_law(c.config.id + ".fta.", c.fta);
    put_law(c.config.id + ".fls.", c.fls);
    v[c.config.id + ".fls_to_fta_total_ratio"] = c.fls_to_fta_total_ratio;
  }
  EXPECT_GE(v.size(), 6u * 2u * 10u);  // six cases, two laws, >= 10 numbers each
  EXPECT_TRUE(
      lincov::testing::MatchesBaseline(v, "tests/data/baselines/lunar_return_tables.json", 1e-8));
}

// Issue 14 acceptance, the default's geometry (configs/mclean1966.yaml, 25 deg N, phi 0.995):
// the seed's trends hold: FLS/FTA total <= 0.65 for 1a and 1b (seed 0.52, 0.54; measured 0.54,
// 0.56; the Apollo-11 site gives 0.82), and the FLS landing-time adjustment (Table VII) is at
// least 3x the landing-time deviation (seed 69 s vs 3.7 s; measured 94.7 s vs 11.7 s; the
// Apollo-11 site gives 12 s vs 12 s). The bounds are the acceptance rules.
TEST(LunarReturnRun, DefaultGeometryShowsTheSeedsTrends) {
  for (const char* id : {"1a", "1b"}) {
    const CaseResult& c = Case(id);
    EXPECT_LE(c.fls_to_fta_total_ratio, 0.65) << id;
    ASSERT_TRUE(c.fls.landing_time_adjustment_rms_s.has_value());
    EXPECT_GE(*c.fls.landing_time_adjustment_rms_s, 3.0 * c.fls.entry.landing_time_deviation_rms_s)
        << id;
  }
}

// Same inputs, 1 or 2 threads: identical numbers (cases are independent; no shared state).
TEST(LunarReturnRun, ThreadCountDoesNotChangeResults) {
  const LunarReturnResults one = RunLunarReturn(ShippedScenario(), 1);
  for (std::size_t i = 0; i < one.cases.size(); ++i) {
    EXPECT_EQ(one.cases[i].fta.corrections_rms_mps, Results().cases[i].fta.corrections_rms_mps);
    EXPECT_EQ(one.cases[i].fls.corrections_rms_mps, Results().cases[i].fls.corrections_rms_mps);
  }
}

// Oracle: the default run. Without the FLS (C4)-W Monte Carlo (LunarReturnRunOptions, the
// sweep's) entry_c4 is absent and everything else the same bits: the Monte Carlos share nothing
// but the draws z_i, which do not depend on how many run (a Monte Carlo that drew its own z after
// another's would shift the streams and change every figure at the 1e-2 level).
TEST(LunarReturnRun, WithoutTheC4MonteCarloTheRestIsUnchanged) {
  RunContext context;
  context.threads = 2;
  LunarReturnRunOptions options;
  options.entry_c4 = false;
  const LunarReturnResults lean = RunLunarReturn(ShippedScenario(), context, options);
  ASSERT_EQ(lean.cases.size(), Results().cases.size());
  for (std::size_t i = 0; i < lean.cases.size(); ++i) {
    const CaseResult& a = lean.cases[i];
    const CaseResult& b = Results().cases[i];
    EXPECT_FALSE(a.fls.entry_c4.has_value());
    EXPECT_TRUE(b.fls.entry_c4.has_value());
    EXPECT_EQ(a.fta.corrections_rms_mps, b.fta.corrections_rms_mps);
    EXPECT_EQ(a.fls.corrections_rms_mps, b.fls.corrections_rms_mps);
    for (const auto& [x, y] :
         {std::pair{&a.fta.entry, &b.fta.entry}, {&a.fls.entry, &b.fls.entry}}) {
      EXPECT_EQ(x->perigee_altitude_rms_km, y->perigee_altitude_rms_km);
      EXPECT_EQ(x->crossrange_rms_km, y->crossrange_rms_km);
      EXPECT_EQ(x->entry_range_deviation_rms_km, y->entry_range_deviation_rms_km);
      EXPECT_EQ(x->landing_time_deviation_rms_s, y->landing_time_deviation_rms_s);
      EXPECT_EQ(x->perigee_altitude_rms_km_linear, y->perigee_altitude_rms_km_linear);
    }
  }
}

TEST(LunarReturnRun, AZeroErrorStateIsTheSixStateExactModel) {
  // The augmented path end to end (config, transition, setup, engine, summaries) against the
  // 6-state engine's exact model: an error state of zero sigma adds nothing, so every figure must
  // be guidance.correction_measurement: correlated's. Tolerance 1e-8 relative: the 6-state
  // engine's square-root Joseph form is ~3e-9 off an extended-precision replay of the same
  // recursion in the spherical-injection cases 1c and 3c, the augmented engine within 1e-14
  // (augmented_engine_test, ExtendedPrecisionReplay), and the two differ by up to 1.8e-9 here.
  // Wiring the 6-state seed model instead (~1e-3 from the second correction), a bias of nonzero
  // sigma, or a budget share in place of a total fails by orders of magnitude.
  const LunarReturnScenario exact = BuildLunarReturn(LoadScenarioConfig(
      "configs/mclean1966.yaml", {"guidance.correction_measurement=correlated"}));
  const LunarReturnScenario augmented = BuildLunarReturn(LoadScenarioConfig(
      "configs/mclean1966.yaml",
      {"guidance.correction_measurement=correlated",
       "error_states=[{name: zero bias, type: measurement_bias, measurements: [subtense], "
       "unit: arcsec, sigma: 0}]"}));
  ASSERT_TRUE(augmented.augmented_transition);
  const LunarReturnResults a = RunLunarReturn(exact, 2);
  const LunarReturnResults b = RunLunarReturn(augmented, 2);
  ASSERT_EQ(a.cases.size(), b.cases.size());
  constexpr double kRel = 1e-8;
  for (std::size_t i = 0; i < a.cases.size(); ++i) {
    for (const auto law : {&CaseResult::fta, &CaseResult::fls}) {
      const LawResult& la = a.cases[i].*law;
      const LawResult& lb = b.cases[i].*law;
      ASSERT_FALSE(la.augmented);
      ASSERT_TRUE(lb.augmented);
      ASSERT_EQ(la.corrections_rms_mps.size(), lb.corrections_rms_mps.size());
      for (std::size_t n = 0; n < la.corrections_rms_mps.size(); ++n) {
        EXPECT_NEAR(lb.corrections_rms_mps[n], la.corrections_rms_mps[n],
                    kRel * la.corrections_rms_mps[n])
            << a.cases[i].config.id << " " << la.law << " correction " << n + 1;
        if (la.previous_correction_error_exact_rms_mps[n]) {
          EXPECT_NEAR(*lb.previous_correction_error_exact_rms_mps[n],
                      *la.previous_correction_error_exact_rms_mps[n],
                      kRel * (*la.previous_correction_error_exact_rms_mps[n]) + 1e-15);
        }
      }
      EXPECT_NEAR(lb.entry.perigee_altitude_rms_km_linear, la.entry.perigee_altitude_rms_km_linear,
                  kRel * la.entry.perigee_altitude_rms_km_linear);
      EXPECT_NEAR(lb.entry.crossrange_rms_km_linear, la.entry.crossrange_rms_km_linear,
                  kRel * la.entry.crossrange_rms_km_linear);
      // The filter knows every error (design = truth): its claim is the truth.
      for (const FilterClaim& c : lb.augmented->claims) {
        EXPECT_NEAR(std::sqrt(c.P_true.trace()), std::sqrt(c.P_claimed.trace()),
                    kRel * std::sqrt(c.P_claimed.trace()));
      }
    }
  }
}

TEST(LunarReturnRun, TheMistunedFilterIsOverConfidentAndCostsVelocity) {
  // configs/mclean1966_mistuned.yaml: the filter assumes half the true observation sigma. Its
  // estimate then trusts the observations too much: the true estimation error exceeds the claim
  // (ratio > 1 at every correction) and the corrections, commanded from a worse estimate, grow
  // against the same config with a tuned filter (correlated, the augmented path's model).
  const LunarReturnScenario mistuned =
      BuildLunarReturn(LoadScenarioConfig("configs/mclean1966_mistuned.yaml"));
  const LunarReturnScenario tuned = BuildLunarReturn(
      LoadScenarioConfig("configs/mclean1966_mistuned.yaml", {"filter.observation_sigma_scale=1"}));
  ASSERT_FALSE(tuned.config.augmentation.active());
  const LunarReturnResults m = RunLunarReturn(mistuned, 2);
  const LunarReturnResults t = RunLunarReturn(tuned, 2);
  for (std::size_t i = 0; i < m.cases.size(); ++i) {
    ASSERT_TRUE(m.cases[i].fta.augmented);
    for (const FilterClaim& c : m.cases[i].fta.augmented->claims) {
      const double true_pos = c.P_true.topLeftCorner<3, 3>().trace();
      const double claimed_pos = c.P_claimed.topLeftCorner<3, 3>().trace();
      EXPECT_GT(true_pos, claimed_pos) << "correction " << c.number;
    }
    EXPECT_GT(m.cases[i].fta.total_rms_mps, t.cases[i].fta.total_rms_mps) << m.cases[i].config.id;
  }
}

}  // namespace
}  // namespace lincov
