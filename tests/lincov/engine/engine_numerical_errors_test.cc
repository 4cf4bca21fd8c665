// The engine's numerical-error paths (lincov/engine/engine.cc Check and the RMS check): a NaN or
// Inf anywhere stops the run with a NumericalError naming the event and the quantity; a
// covariance that loses definiteness at an observation stops the run the same way. Oracle: setups
// broken by hand at a known event.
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

EngineSetup CaseSetup() {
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
  EngineSetup setup = CaseSetup();
  setup.measurements.at(2).Q(1, 1) = kNaN;  // observation 3
  const std::string what = ErrorOf(setup, fta);
  EXPECT_NE(what.find("P after observation 3 "), std::string::npos) << what;
  EXPECT_NE(what.find(setup.label), std::string::npos) << what;
}

TEST(EngineNumericalErrors, InfInTheInjectionDispersionNamesTheFirstCorrection) {
  // W is first used at a correction (observations leave it alone): an Inf in W0 is found there,
  // and named so.
  const LunarReturnScenario& s = ShippedScenario();
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  EngineSetup setup = CaseSetup();
  setup.W0(0, 0) = kInf;
  const std::string what = ErrorOf(setup, fta);
  const std::string first =
      "correction " + std::to_string(NumberOfFirst(setup, EventKind::kCorrection));
  EXPECT_NE(what.find("after " + first + " "), std::string::npos) << what;
  EXPECT_NE(what.find(setup.label), std::string::npos) << what;
}

TEST(EngineNumericalErrors, LossOfDefinitenessStopsTheRunAtThatEvent) {
  // P0 made diagonal with its last (z velocity) variance negated: far beyond
  // kPsdRelativeTolerance. The observation update refuses an indefinite P (ObserveJoseph), in
  // every build: the error names the first observation.
  const LunarReturnScenario& s = ShippedScenario();
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  EngineSetup setup = CaseSetup();
  setup.P0 = Matrix6d(setup.P0.diagonal().asDiagonal());
  setup.P0(5, 5) = -setup.P0(5, 5);
  const std::string what = ErrorOf(setup, fta);
  EXPECT_NE(what.find("P after observation 1 "), std::string::npos) << what;
  // The intact setup runs clean.
  EXPECT_EQ(RunLinearCovariance(CaseSetup(), fta).psd_warnings, 0);
}

}  // namespace
}  // namespace lincov
