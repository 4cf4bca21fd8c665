// The engine's numerical-error paths (lincov/engine/engine.cc Check and the RMS check): a NaN or
// Inf anywhere stops the run with a NumericalError naming the event and the quantity; a
// covariance that loses definiteness stops a debug build the same way and is counted in
// psd_warnings by a release build. Oracle: setups broken by hand at a known event.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "lincov/engine/engine.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/sampling/psd_check.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"

namespace lincov {
namespace {

using lincov::testing::ShippedScenario;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The message of the NumericalError the run throws ("" if none).
std::string ErrorOf(const EngineSetup& setup, const GuidanceLaw& law) {
  try {
    RunLinearCovariance(setup, law);
  } catch (const NumericalError& e) {
    return e.what();
  }
  return "";
}

EngineSetup Setup() {
  return MakeEngineSetup(ShippedScenario(), ShippedScenario().config.cases[3], WUpdate::kC4);
}

int NumberOfFirst(const EngineSetup& s, EventKind kind) {
  for (const Event& e : s.events)
    if (e.kind == kind) return e.number;
  return 0;
}

TEST(EngineNumericalErrors, NaNInAMeasurementNamesThatObservation) {
  const LunarReturnScenario& s = ShippedScenario();
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  EngineSetup setup = Setup();
  setup.measurements.at(2).Q(1, 1) = kNaN;  // observation 3
  const std::string what = ErrorOf(setup, fta);
  EXPECT_NE(what.find("P after observation 3 "), std::string::npos) << what;
  EXPECT_NE(what.find(setup.label), std::string::npos) << what;
}

TEST(EngineNumericalErrors, InfInTheInjectionDispersionNamesTheFirstCorrection) {
  // W is checked after corrections (observations leave it alone): an Inf in W0 is found after
  // the first correction, and named so.
  const LunarReturnScenario& s = ShippedScenario();
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  EngineSetup setup = Setup();
  setup.W0(0, 0) = kInf;
  const std::string what = ErrorOf(setup, fta);
  const std::string first =
      "correction " + std::to_string(NumberOfFirst(setup, EventKind::kCorrection));
  EXPECT_NE(what.find("after " + first + " "), std::string::npos) << what;
  EXPECT_EQ(what.rfind("W", 0), 0u) << what;  // "W after ..." or "W (C4) after ..."
}

TEST(EngineNumericalErrors, LossOfDefinitenessIsCountedOrStopsTheRun) {
  // P0 made diagonal with its last (z velocity) variance negated: an eigenvalue of
  // -P0(5,5) ~ -1e-8 km^2/s^2 against a largest ~1e1 km^2, -1e-9 relative, far beyond
  // kPsdRelativeTolerance = 1e-12; observations (position columns of H only) cannot restore it,
  // and W - P stays positive, so no NaN follows. The first observation's check fires.
  const LunarReturnScenario& s = ShippedScenario();
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  EngineSetup setup = Setup();
  setup.P0 = Matrix6d(setup.P0.diagonal().asDiagonal());
  setup.P0(5, 5) = -setup.P0(5, 5);
#ifdef NDEBUG
  EngineResult r;
  ASSERT_NO_THROW(r = RunLinearCovariance(setup, fta));
  EXPECT_GT(r.psd_warnings, 0);
  // The intact setup has none.
  EXPECT_EQ(RunLinearCovariance(Setup(), fta).psd_warnings, 0);
#else
  const std::string what = ErrorOf(setup, fta);
  EXPECT_NE(what.find("P after observation 1 "), std::string::npos) << what;
#endif
}

}  // namespace
}  // namespace lincov
