#pragma once
// The lunar return of seed 001 behind the scenario interface (lincov/scenario/scenario.h): what
// `lincov run configs/mclean1966.yaml` and the Python module's run() call.
//
// Takes --seed (the entry-phase Monte Carlo's entry.seed), --compare CONFIG (a second schedule,
// same --set and --seed) and --oem FILE (the reference with the W and P covariances of one case
// and law after each correction, CCSDS OEM 2.0 KVN).
#include <string>

#include "lincov/lunar_return/lunar_return.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/scenario/scenario.h"

namespace lincov {

/// The lunar-return scenario kind ("lunar_return").
const Scenario& LunarReturnKind();

/// The typed results and scenario inside an output of LunarReturnKind().Run (the Python module's
/// r.case(...)); nullptr when `output` is another scenario's.
const LunarReturnResults* LunarReturnResultsOf(const ScenarioOutput& output);
const LunarReturnScenario* LunarReturnScenarioOf(const ScenarioOutput& output);

/// The overrides of a request: its --set values, then entry.seed=SEED when a seed is given.
std::vector<std::string> LunarReturnOverrides(const RunRequest& request);

/// The config of `input` with only the case `case_id` (for `lincov validate`: the linear run then
/// costs one case, not the whole table). @throws ConfigError, BadRequest (unknown case id, naming
/// the config's cases).
ScenarioConfig SingleCaseConfig(const ConfigInput& input, const std::string& case_id);

/// What `lincov trajectory` prints: the reference, its arrival parameters, the targeting report.
std::string TrajectorySummary(const LunarReturnScenario& scenario);

/// Table II and Table IV on the terminal (what `lincov run` prints after the trajectory).
std::string ResultsSummary(const LunarReturnResults& results);

}  // namespace lincov
