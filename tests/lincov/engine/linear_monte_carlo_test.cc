#include "lincov/engine/linear_monte_carlo.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "lincov/lunar_return/lunar_return_run.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"

namespace lincov {
namespace {

using lincov::testing::ShippedScenario;

// Issue 3 acceptance: sample injection errors, observation noise and the actual App. B error
// draws, run the linear filter and guidance on the same STMs; every RMS correction agrees with
// the engine within 4 standard errors at N = 20 000 (fixed seed). The standard error is
// estimated from the samples (delta method on the mean square); 4 SE leaves a 6e-5 two-sided
// chance per comparison. Model differences the engine makes, both far below 4 SE (~1 %):
// S is first order in the pointing angle (relative error ~ eps^2 ~ 3e-4), and (C4) neglects
// the -B S_M B^T correlation of the estimate after a correction (< 0.5 % here, error_budget_test).
TEST(LinearMonteCarlo, EngineRmsCorrectionsAgreeWithinFourStandardErrors) {
  const LunarReturnScenario& s = ShippedScenario();
  constexpr int kSamples = 20000;
  constexpr double kStandardErrors = 4.0;
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  const FixedLandingSite fls(*s.table, s.t_perigee(), s.psi_p);
  std::uint64_t seed = 1965;
  for (const char* id : {"1b", "3b", "1c"}) {
    const CaseConfig* cs = nullptr;
    for (const auto& c : s.config.cases) {
      if (c.id == id) cs = &c;
    }
    ASSERT_NE(cs, nullptr);
    for (const GuidanceLaw* law :
         {static_cast<const GuidanceLaw*>(&fta), static_cast<const GuidanceLaw*>(&fls)}) {
      const EngineSetup setup = MakeEngineSetup(s, *cs, WUpdate::kC4);
      const EngineResult run = RunLinearCovariance(setup, *law);
      const LinearMonteCarloResult mc = RunLinearMonteCarlo(setup, run, kSamples, seed++);
      for (std::size_t n = 0; n < run.corrections.size(); ++n) {
        const double linear = run.corrections[n].rms_kms;
        std::printf("%s %s correction %zu: MC %.4f m/s (SE %.4f), linear %.4f m/s\n", id,
                    law->id().c_str(), n + 1, mc.Rms(n) * 1e3, mc.RmsStandardError(n) * 1e3,
                    linear * 1e3);
        EXPECT_NEAR(mc.Rms(n), linear, kStandardErrors * mc.RmsStandardError(n))
            << id << " " << law->id() << " correction " << n + 1 << ": MC " << mc.Rms(n) * 1e3
            << " m/s, linear " << linear * 1e3 << " m/s, SE " << mc.RmsStandardError(n) * 1e3;
      }
    }
  }
}

// Determinism: the same seed gives the same numbers.
TEST(LinearMonteCarlo, SameSeedSameResult) {
  const LunarReturnScenario& s = ShippedScenario();
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  const EngineSetup setup = MakeEngineSetup(s, s.config.cases[3], WUpdate::kC4);
  const EngineResult run = RunLinearCovariance(setup, fta);
  const LinearMonteCarloResult a = RunLinearMonteCarlo(setup, run, 100, 7);
  const LinearMonteCarloResult b = RunLinearMonteCarlo(setup, run, 100, 7);
  EXPECT_EQ(a.mean_square, b.mean_square);
}

}  // namespace
}  // namespace lincov
