#include "lincov/lunar_return/lunar_return_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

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

// Mechanization errors only add to the corrections (Table II, a vs b rows), and the totals are
// the sum of the per-correction RMS values (as Table II adds them).
TEST(LunarReturnRun, MechanizationErrorsAddAndTotalsSum) {
  for (const char* pair : {"1", "2", "3"}) {
    const CaseResult& a = Case(std::string(pair) + "a");
    const CaseResult& b = Case(std::string(pair) + "b");
    for (std::size_t n = 0; n < 3; ++n) {
      EXPECT_GE(b.fta.corrections_rms_mps[n], a.fta.corrections_rms_mps[n]);
      EXPECT_GE(b.fls.corrections_rms_mps[n], a.fls.corrections_rms_mps[n]);
    }
  }
  for (const CaseResult& c : Results().cases) {
    double sum = 0.0;
    for (double v : c.fls.corrections_rms_mps) sum += v;
    EXPECT_DOUBLE_EQ(sum, c.fls.total_rms_mps);
    EXPECT_DOUBLE_EQ(c.fls_to_fta_total_ratio, c.fls.total_rms_mps / c.fta.total_rms_mps);
    // FLS requires less corrective velocity than FTA (seed's central finding, Table II).
    EXPECT_LT(c.fls_to_fta_total_ratio, 1.0) << c.config.id;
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

}  // namespace
}  // namespace lincov
