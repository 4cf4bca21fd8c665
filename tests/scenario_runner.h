#pragma once
// Runs a config the way `lincov run` does (the one run path: registry -> Scenario::Check/Run ->
// WriteScenarioReport, failures through DescribeFailure), for tests of a scenario's report.
#include <string>
#include <vector>

namespace lincov::testing {

/// Runs `config` with `overrides` (--set values) on `threads` workers; writes the report to
/// `dir` (none when empty) and results.json to `json_path` (none when empty). Returns the exit
/// status `lincov run` would give (0, 1, 2, 130).
int RunScenario(const std::string& config, const std::vector<std::string>& overrides,
                const std::string& dir, int threads = 1, const std::string& json_path = "");

}  // namespace lincov::testing
