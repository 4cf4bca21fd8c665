#pragma once
// JSON forms of the results: the stable keys of `lincov trajectory --json` and `lincov run
// --json` (issues 2-4). Keys may be added; none is renamed.
#include <nlohmann/json.hpp>

#include "lincov/lunar_return/lunar_return.h"
#include "lincov/lunar_return/lunar_return_run.h"

namespace lincov {

/// Reference summary (issue 2, item 5).
nlohmann::json TrajectoryJson(const LunarReturnScenario& scenario);

/// Per-case results (issue 3, item 7).
nlohmann::json ResultsJson(const LunarReturnScenario& scenario, const LunarReturnResults& results);

/// JSON text with a fixed number format (17 significant digits, shortest round trip) so equal
/// results give byte-identical files.
std::string DumpJson(const nlohmann::json& j);

}  // namespace lincov
