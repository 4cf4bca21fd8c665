#pragma once
// Loading and validating a scenario file (configs/*.yaml) into ScenarioConfig
// (scenario_config.h). Validation lives in one place, config_loader.cc: every key known, every
// value typed and range-checked with its unit, cross-field rules (times increasing, corrections
// before entry, unique case ids, a positive semi-definite injection covariance, an epoch inside
// ERFA's validity), written with the toolkit of lincov/config/ (schema.h). Command-line
// overrides (`--set KEY=VALUE`) are applied to the YAML tree before validation, so they meet
// exactly the same checks as the file.
//
// Every failure is a ConfigError whose what() is one line:
//   FILE:LINE:COLUMN: KEY.PATH: expected WHAT, found WHAT
// (line and column 1-based), or, for a value that came from an override,
//   --set KEY: [KEY.PATH: ]expected WHAT, found WHAT
// The KEY.PATH is omitted there when it is the override's own key.
//
// Example:
//   try {
//     const ScenarioConfig cfg = LoadScenarioConfig("configs/mclean1966.yaml",
//                                                   {"schedule.corrections[2].time_h=53"});
//   } catch (const ConfigError& e) {
//     std::cerr << e.what() << "\n";  // one line
//     return 2;                        // exit status for bad input (issue 2, 5, 7)
//   }
//
// Which keys are required: scenario; reference and all its keys; injection.standard_upper;
// schedule.observations and schedule.corrections (each block's start_h, step_h, count; each
// correction's time_h); cases (non-empty; each case's id and k_sigma). Everything else may be
// omitted and then keeps the in-class default of scenario_config.h (App. B's error models,
// the integrator tolerances, etc.).
#include <string>
#include <vector>

#include "lincov/config/config_error.h"
#include "lincov/config/yaml_source.h"  // SplitOverride, ParseConfigPath, IsValidConfigPath
#include "lincov/lunar_return/scenario_config.h"

namespace lincov {

/// Reads the YAML file at `path`, applies `overrides` ("KEY=VALUE", VALUE parsed as YAML, in
/// order), validates, and returns the scenario. source_path is set to `path`.
/// @throws ConfigError on any unreadable file, YAML syntax error, or invalid content.
ScenarioConfig LoadScenarioConfig(const std::string& path,
                                  const std::vector<std::string>& overrides = {});

/// As LoadScenarioConfig, from text; `source_name` stands for the file name in messages.
ScenarioConfig LoadScenarioConfigFromString(const std::string& yaml_text,
                                            const std::string& source_name,
                                            const std::vector<std::string>& overrides = {});

/// Writes `config` as YAML in the schema of configs/mclean1966.yaml, numbers in their shortest
/// exact decimal form, so that LoadScenarioConfigFromString(DumpScenarioConfig(c)) == c.
std::string DumpScenarioConfig(const ScenarioConfig& config);

/// Observation times of a schedule, hours after TEI, in schedule order
/// (block b contributes start_h + k step_h, k = 0 .. count-1).
std::vector<double> ObservationTimesH(const ScheduleConfig& schedule);

/// Field-by-field equality (exact for doubles). ScenarioConfig's source_path is not compared:
/// it records where a config came from, not what it says.
bool operator==(const ReferenceConfig& a, const ReferenceConfig& b);
bool operator==(const DynamicsConfig& a, const DynamicsConfig& b);
bool operator==(const InjectionConfig& a, const InjectionConfig& b);
bool operator==(const ErrorConfig& a, const ErrorConfig& b);
bool operator==(const ObservationBlock& a, const ObservationBlock& b);
bool operator==(const CorrectionConfig& a, const CorrectionConfig& b);
bool operator==(const ScheduleConfig& a, const ScheduleConfig& b);
bool operator==(const GuidanceConfig& a, const GuidanceConfig& b);
bool operator==(const CaseConfig& a, const CaseConfig& b);
bool operator==(const EntryConfig& a, const EntryConfig& b);
bool operator==(const ReportConfig& a, const ReportConfig& b);
bool operator==(const ScenarioConfig& a, const ScenarioConfig& b);
inline bool operator!=(const ReferenceConfig& a, const ReferenceConfig& b) { return !(a == b); }
inline bool operator!=(const DynamicsConfig& a, const DynamicsConfig& b) { return !(a == b); }
inline bool operator!=(const InjectionConfig& a, const InjectionConfig& b) { return !(a == b); }
inline bool operator!=(const ErrorConfig& a, const ErrorConfig& b) { return !(a == b); }
inline bool operator!=(const ObservationBlock& a, const ObservationBlock& b) { return !(a == b); }
inline bool operator!=(const CorrectionConfig& a, const CorrectionConfig& b) { return !(a == b); }
inline bool operator!=(const ScheduleConfig& a, const ScheduleConfig& b) { return !(a == b); }
inline bool operator!=(const GuidanceConfig& a, const GuidanceConfig& b) { return !(a == b); }
inline bool operator!=(const CaseConfig& a, const CaseConfig& b) { return !(a == b); }
inline bool operator!=(const EntryConfig& a, const EntryConfig& b) { return !(a == b); }
inline bool operator!=(const ScenarioConfig& a, const ScenarioConfig& b) { return !(a == b); }

}  // namespace lincov
