// Whole-flight nonlinear Monte Carlo vs the linear engine (lincov/validation.h). The oracle is the
// linear engine (RunLunarReturn: App. C covariance recursion); the Monte Carlo shares none of its
// code (true trajectory by nonlinear integration, its own Kalman filter, App. B's actual error
// draw), so agreement within sampling bounds checks both.
#include "lincov/lunar_return/validation.h"

#include <gtest/gtest.h>

#include <atomic>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <iostream>

#include "tests/lincov/lunar_return/scenario_fixture.h"

namespace lincov {
namespace {

// N = 1000 flights (both laws) of case 1b: ~1.5 s wall on 2 threads, ~2.5 s on one core (Release).
// At N = 1000 an RMS has a relative standard error of about 1/sqrt(2 N nu_1) ~ 2.2 % (nu_1 = 1, a
// Gaussian scalar).
constexpr int kSamples = 1000;
constexpr std::uint64_t kSeed = 20240601;
// The bound of each figure: its RMS interval from sampling theory (chi-square with the effective
// degrees of freedom, see validation.h; the Table II total a delta-method normal interval) at a
// per-figure level chosen by Bonferroni so that the 20 checked figures together fail by chance
// with probability <= kFamilyFalseFailure, widened by the model error of the linear theory and
// nothing more. Model error: linear theory neglects second-order terms, O(dispersion / scale)
// ~ 1e-3 at k_sigma = 1, and S is first order in the 1 deg pointing error, ~1e-4; so the
// allowance is kModelError = 1e-3. At N = 1000 and the per-figure level 1 - 0.01/20 the interval
// is about -8 % / +9 % of the RMS for a Gaussian figure (z = 3.48 on a relative standard error
// of ~2.2 %), wider for heavy-tailed ones (TEST BoundRejectsATenPercentError).
constexpr double kFamilyFalseFailure = 0.01;
constexpr int kCheckedFigures = 20;
constexpr double kTestConfidence = 1.0 - kFamilyFalseFailure / kCheckedFigures;
constexpr double kModelError = 1e-3;

const LunarReturnResults& Linear() {
  static const LunarReturnResults r = RunLunarReturn(testing::ShippedScenario(), 2);
  return r;
}

const ValidationReport& Report1b() {
  static const ValidationReport r = [] {
    ValidationOptions opt;
    opt.case_id = "1b";
    opt.samples = kSamples;
    opt.seed = kSeed;
    opt.threads = 2;
    opt.confidence = kTestConfidence;
    ValidationReport rep = RunValidation(testing::ShippedScenario(), opt, &Linear());
    std::cout << ValidationTable(rep);
    return rep;
  }();
  return r;
}

// Figures whose linear value is the seed's bookkeeping of the FLS adjustments, (C13) summed over
// corrections with W just before each (and the totals that root-sum-square it in), or the same
// from psi_p* of the (C4) W1 (lincov/lunar_return_run.cc). The Monte Carlo measures the adjustment
// directly (satisfactory trajectory vs reference); these are checked separately below.
bool IsAdjustmentBookkeeping(const std::string& name) {
  return name == "entry_range_adjustment_rms_km" || name == "landing_time_adjustment_rms_s" ||
         name == "entry_range_total_rms_km" || name == "landing_time_total_rms_s" ||
         name == "entry_range_adjustment_from_w_rms_km" ||
         name == "landing_time_adjustment_from_w_rms_s" ||
         name == "entry_range_adjustment_c13_w_minus_p_rms_km" ||
         name == "landing_time_adjustment_c13_w_minus_p_rms_s";
}

bool InsideBound(const ValidationFigure& f, double linear) {
  return linear >= f.ci_lo * (1.0 - kModelError) && linear <= f.ci_hi * (1.0 + kModelError);
}

TEST(Validation, Case1bAgreesWithLinearTheoryWithinSamplingBounds) {
  const ValidationReport& r = Report1b();
  EXPECT_EQ(r.samples, kSamples);
  EXPECT_EQ(r.failed_samples, 0) << r.first_failure;
  EXPECT_FALSE(r.cancelled);
  // 3 corrections + total + 4 terminal figures (FTA); FLS adds 4 x 2 adjustments, 2 totals and
  // the 2 (C4) deviations.
  ASSERT_EQ(r.figures.size(), 8u + 20u);
  int checked = 0;
  for (const ValidationFigure& f : r.figures) {
    EXPECT_EQ(f.n, kSamples) << f.law << " " << f.name;
    EXPECT_GT(f.monte_carlo, 0.0) << f.law << " " << f.name;
    if (IsAdjustmentBookkeeping(f.name)) continue;
    ++checked;
    EXPECT_TRUE(InsideBound(f, f.linear))
        << f.law << " " << f.name << ": linear " << f.linear << " MC " << f.monte_carlo
        << " interval at " << kTestConfidence << ": [" << f.ci_lo << ", " << f.ci_hi << "] (+-"
        << kModelError << ")";
  }
  EXPECT_EQ(checked, kCheckedFigures);
}

// The seed's (C13) sums psi* W psi*^T with W just before each correction, but a correction adjusts
// the arrival parameters by psi* xhat, whose covariance is psi* (W - P) psi*^T: the estimation
// error at correction n is counted again at correction n+1 (where it is part of W), so (C13)
// overstates the accumulated adjustment. Measured: the Monte Carlo adjustment lies clearly below
// the (C13) value; (C13) on W - P (which still neglects the correlation of the adjustments of
// successive corrections) is at least twice as close; the exact linear value, J W1 J^T, agrees
// within the bound (test above).
// This is a finding of the near-singular Apollo-11-site geometry (configs/
// mclean1966_apollo11_site.yaml, issue 14), where the adjustments (~5 km, 12 s) are of the size
// of the estimation error counted twice. On the well-conditioned default the adjustments are
// ~7x larger and (C13) agrees with the Monte Carlo (measured 37.5 vs 36.8 km and 94.7 vs
// 92.2 s, within the sampling interval) while the W - P sum is ~39 % low, so the test runs on
// the Apollo-11 site.
TEST(Validation, SeedC13OverstatesTheAdjustments) {
  static const LunarReturnResults linear = RunLunarReturn(testing::Apollo11SiteScenario(), 2);
  static const ValidationReport r = [] {
    ValidationOptions opt;
    opt.case_id = "1b";
    opt.samples = kSamples;
    opt.seed = kSeed;
    opt.threads = 2;
    opt.confidence = kTestConfidence;
    return RunValidation(testing::Apollo11SiteScenario(), opt, &linear);
  }();
  auto find = [&](const std::string& name) -> const ValidationFigure& {
    for (const ValidationFigure& f : r.figures) {
      if (f.law == "fls" && f.name == name) return f;
    }
    throw std::out_of_range(name);
  };
  for (const std::string q : {"entry_range", "landing_time"}) {
    const std::string unit = q == "entry_range" ? "km" : "s";
    const ValidationFigure& c13 = find(q + "_adjustment_rms_" + unit);
    const ValidationFigure& wp = find(q + "_adjustment_c13_w_minus_p_rms_" + unit);
    EXPECT_GT(c13.linear, c13.ci_hi * (1.0 + kModelError))
        << c13.name << ": linear " << c13.linear << " MC " << c13.monte_carlo;
    EXPECT_LT(std::abs(wp.rel_diff), 0.5 * std::abs(c13.rel_diff)) << wp.name;
  }
}

// The comparison has power: the same Monte Carlo against the linear results of a different case
// fails. Case 1c (spherical injection, 1 km and 1 m/s per axis) needs a first correction of
// ~3.2 m/s against 1b's ~1.8 m/s, far outside the bound.
TEST(Validation, BoundRejectsTheWrongCase) {
  const CaseResult* c1c = nullptr;
  for (const CaseResult& cr : Linear().cases) {
    if (cr.config.id == "1c") c1c = &cr;
  }
  ASSERT_NE(c1c, nullptr);
  int rejected = 0;
  for (const ValidationFigure& f : Report1b().figures) {
    if (f.name != "corrections_rms_mps[0]") continue;
    const LawResult& lr = f.law == "fta" ? c1c->fta : c1c->fls;
    if (!InsideBound(f, lr.corrections_rms_mps[0])) ++rejected;
  }
  EXPECT_EQ(rejected, 2);
}

// Power: the bound of every Table II figure (RMS corrections and total: |v_a| has ~3 degrees of
// freedom per sample) excludes the linear value made 10 % larger or smaller, so a 10 % error in
// the linear theory there is caught. The entry figures are heavier-tailed (Satterthwaite nu_1 <
// 1: perigee altitude and entry range, whose intervals reach +14 % / +15 % of the linear value at
// this seed) and reject a 20 % error.
TEST(Validation, BoundRejectsATenPercentError) {
  for (const ValidationFigure& f : Report1b().figures) {
    if (IsAdjustmentBookkeeping(f.name)) continue;
    const bool table2 = f.name.rfind("corrections_rms_mps", 0) == 0 || f.name == "total_rms_mps";
    const double error = table2 ? 0.10 : 0.20;
    // The half-width of the bound (sampling interval plus the model allowance) is below the error:
    // a property of N and the figure's spread, not of where this seed's sample fell (with the
    // fixed-algorithm App. B draws, correction 3's sample fell low enough that linear x 0.9 is
    // inside its interval, so "linear x 0.9 is outside" would test the seed, not the power).
    const double half_width = 0.5 * (f.ci_hi * (1.0 + kModelError) - f.ci_lo * (1.0 - kModelError));
    EXPECT_LT(half_width, error * f.linear) << f.law << " " << f.name;
  }
}

TEST(Validation, SameSeedSameNumbersForAnyThreadCount) {
  ValidationOptions opt;
  opt.case_id = "1b";
  opt.samples = 6;
  opt.seed = kSeed;
  opt.threads = 1;
  const ValidationReport one = RunValidation(testing::ShippedScenario(), opt, &Linear());
  opt.threads = 2;
  const ValidationReport two = RunValidation(testing::ShippedScenario(), opt, &Linear());
  ASSERT_EQ(one.figures.size(), two.figures.size());
  for (std::size_t k = 0; k < one.figures.size(); ++k) {
    // Bitwise: each sample has its own stream and slot; the reduction is in index order.
    EXPECT_EQ(one.figures[k].monte_carlo, two.figures[k].monte_carlo) << one.figures[k].name;
    EXPECT_EQ(one.figures[k].mean, two.figures[k].mean) << one.figures[k].name;
  }
  // The first 6 samples of the N = 400 run are these samples: sample i depends on (seed, i) only.
  const ValidationSetup setup = BuildValidationSetup(testing::ShippedScenario(), "1b");
  const ValidationSample a = RunValidationSample(testing::ShippedScenario(), setup, kSeed, 3);
  const ValidationSample b = RunValidationSample(testing::ShippedScenario(), setup, kSeed, 3);
  const ValidationSample other = RunValidationSample(testing::ShippedScenario(), setup, kSeed, 4);
  ASSERT_TRUE(a.ok() && other.ok());
  EXPECT_EQ(a.fta.correction_kms, b.fta.correction_kms);
  EXPECT_NE(a.fta.correction_kms, other.fta.correction_kms);
}

TEST(Validation, CancelStopsTheRun) {
  std::atomic<bool> cancel{true};
  ValidationOptions opt;
  opt.case_id = "1b";
  opt.samples = 4;
  opt.cancel = &cancel;
  const ValidationReport r = RunValidation(testing::ShippedScenario(), opt, &Linear());
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(r.samples, 0);
}

TEST(Validation, UnknownCaseIsBadInput) {
  ValidationOptions opt;
  opt.case_id = "9z";
  EXPECT_THROW(RunValidation(testing::ShippedScenario(), opt, &Linear()), std::invalid_argument);
}

// The interval: for nu_1 = 1 (Gaussian scalar) it is the textbook chi-square interval of a
// standard deviation, sigma^2 in [N s^2 / chi2_{1-a/2}(N), N s^2 / chi2_{a/2}(N)]; checked against
// the tabulated quantiles of chi2(10) (Abramowitz & Stegun Table 26.8: 0.025 -> 3.24697,
// 0.975 -> 20.4832), to the table's 6 digits.
TEST(Validation, ChiSquareIntervalMatchesTable) {
  const auto [lo, hi] = RmsChiSquareInterval(1.0, 10.0, 0.95);
  EXPECT_NEAR(lo, std::sqrt(10.0 / 20.4832), 1e-5);
  EXPECT_NEAR(hi, std::sqrt(10.0 / 3.24697), 1e-5);
  EXPECT_THROW(RmsChiSquareInterval(1.0, 0.0, 0.95), std::invalid_argument);
}

TEST(Validation, JsonHasTheIssueKeys) {
  const nlohmann::json j = ValidationJson(Report1b());
  EXPECT_EQ(j.at("samples").get<int>(), kSamples);
  EXPECT_EQ(j.at("seed").get<std::uint64_t>(), kSeed);
  EXPECT_EQ(j.at("failed_samples").get<int>(), 0);
  const nlohmann::json& f = j.at("figures").at(0);
  EXPECT_EQ(f.at("name").get<std::string>(), "corrections_rms_mps[0]");
  EXPECT_EQ(f.at("law").get<std::string>(), "fta");
  EXPECT_EQ(f.at("ci95").size(), 2u);
  EXPECT_TRUE(f.at("within").is_boolean());
  EXPECT_TRUE(f.at("linear").is_number());
  EXPECT_TRUE(f.at("monte_carlo").is_number());
}

}  // namespace
}  // namespace lincov
