#pragma once
// JSON forms of the results: the stable keys of `lincov trajectory --json` and `lincov run
// --json` (issues 2-4). Keys may be added; none is renamed.
#include <nlohmann/json.hpp>

#include "lincov/lunar_return/lunar_return.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/scenario/results_json.h"  // DumpJson, ResultsEnvelope

namespace lincov {

/// Reference summary (issue 2, item 5).
nlohmann::json TrajectoryJson(const LunarReturnScenario& scenario);

/// Per-case results (issue 3, item 7), in the envelope {"kind": "lunar_return", "name": the
/// config's name} (ResultsEnvelope); "scenario" (also the config's name) is kept for old readers.
nlohmann::json ResultsJson(const LunarReturnScenario& scenario, const LunarReturnResults& results);

}  // namespace lincov
