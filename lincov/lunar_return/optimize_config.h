#pragma once
// The problem of `lincov optimize` (issue 18): which schedule values of a lunar-return scenario
// the optimizer may change (decision variables with bounds), what it minimises (total RMS
// velocity correction of one guidance law, summed with weights over cases), and the constraints
// on the linearized terminal statistics. Read from the `optimize:` section of a problem file
// (configs/mclean1966_optimize.yaml) with the config toolkit (lincov/config/schema.h): an unknown
// key or a bad value is a ConfigError "FILE:LINE:COL: optimize.KEY: expected WHAT, found WHAT"
// (exit 2), an override "--set optimize.KEY=VALUE" meets the same checks.
//
// The problem file names its scenario (optimize.scenario, a lunar_return config, relative to the
// problem file) instead of repeating it, so the problem follows the scenario's geometry. The
// scenario's schedule is the template; optimize.added_observations appends one observation block
// to it (its count may be enumerated down to 0: the block is then absent). Variables address the
// template by the YAML paths of --set:
//   schedule.corrections[I].time_h                     continuous, h after TEI
//   schedule.observations[I].start_h | .step_h         continuous, h
//   schedule.observations[I].count                     discrete (values: integers >= 0)
//   schedule.observations[I].body                      discrete (values: earth | moon | larger)
// Continuous variables are searched by NLopt (optimize.h); discrete ones by enumeration of the
// cartesian product of their values.
//
// Example:
//   const OptimizeConfig p = LoadOptimizeConfig("configs/mclean1966_optimize.yaml", {});
//   // p.scenario.schedule is the template; p.continuous[0].key.text, p.constraints...
#include <optional>
#include <string>
#include <vector>

#include "lincov/config/config_error.h"
#include "lincov/engine/schedule.h"
#include "lincov/lunar_return/scenario_config.h"

namespace lincov {

/// Which schedule value a variable sets.
enum class ScheduleField { kCorrectionTime, kBlockStart, kBlockStep, kBlockCount, kBlockBody };

/// A parsed variable key, e.g. schedule.observations[3].count -> {kBlockCount, 3}.
struct ScheduleKey {
  ScheduleField field{ScheduleField::kCorrectionTime};
  int index{0};      ///< 0-based correction or block index in the template
  std::string text;  ///< as written (for tables and messages)
};

/// A continuous decision variable in [min, max] (h).
struct ContinuousVariable {
  ScheduleKey key;
  double min{0.0};
  double max{0.0};
};

/// A discrete decision variable: one of `values` (counts for kBlockCount, bodies for
/// kBlockBody), enumerated in the order written.
struct DiscreteVariable {
  ScheduleKey key;
  std::vector<int> counts;
  std::vector<ObservedBody> bodies;
  std::size_t size() const {
    return key.field == ScheduleField::kBlockCount ? counts.size() : bodies.size();
  }
};

/// One case of the objective: weight x total RMS correction of the law (m/s).
struct WeightedCase {
  std::string id;
  double weight{1.0};
};

/// Constraints on the linearized terminal statistics (J W J^T of lincov/entry_phase.h, with the
/// FLS adjustments for the landing time) of every objective case, and on the schedule.
struct OptimizeConstraints {
  std::optional<double> perigee_altitude_rms_km;  ///< RMS vacuum perigee-altitude error, km
  std::optional<double> crossrange_rms_km;        ///< RMS crossrange, km
  std::optional<double> landing_time_rms_s;       ///< RMS landing-time total deviation, s
  /// The final correction at least this long before entry (h); 0 = only before entry.
  double final_correction_before_entry_h{0.0};
};

/// The Pareto front: minimum objective for `points` perigee-altitude limits evenly spaced in
/// [min_km, max_km].
struct ParetoConfig {
  double min_km{1.0};
  double max_km{3.0};
  int points{12};
};

/// NLopt's stopping rules of one local run.
struct LocalSearchConfig {
  int max_evaluations{300};  ///< per local run
  double xtol_h{1e-3};       ///< absolute step tolerance of every variable, h
};

struct OptimizeConfig {
  std::string source_path;              ///< the problem file
  std::string scenario_path;            ///< optimize.scenario resolved against the problem file
  ScenarioConfig scenario;              ///< loaded; schedule = template incl. added_observations
  std::vector<std::string> seed_paths;  ///< optimize.seeds resolved
  std::vector<ScheduleConfig> seed_schedules;  ///< their schedules (as written)
  std::string law{"fls"};                      ///< "fta" | "fls"
  std::vector<WeightedCase> cases;
  bool has_added_block{false};  ///< the template's last block came from added_observations
  std::vector<ContinuousVariable> continuous;
  std::vector<DiscreteVariable> discrete;
  OptimizeConstraints constraints;
  ParetoConfig pareto;
  LocalSearchConfig local;
};

/// The largest number of discrete combinations (each costs one local run per start).
inline constexpr std::size_t kMaxDiscreteCombinations = 1000;

/// Reads and validates the problem file; `overrides` ("optimize.KEY=VALUE") apply to it,
/// `scenario_overrides` ("KEY=VALUE") to the scenario and to every seed. Checks beyond the
/// schema: every key addresses the template (an index past the end names the count of
/// corrections or blocks), no schedule value has two variables, bounds min <= max with the
/// template's value irrelevant, every case id exists, every seed's schedule is expressible by
/// the variables (its blocks and corrections those of the template, values inside the bounds
/// are not required: a start is clamped).
/// @throws ConfigError on any failure (nothing has run).
OptimizeConfig LoadOptimizeConfig(const std::string& path,
                                  const std::vector<std::string>& overrides,
                                  const std::vector<std::string>& scenario_overrides = {});

/// Parses a variable key (see the file comment).
/// @throws std::invalid_argument with the expected forms if `text` is none of them.
ScheduleKey ParseScheduleKey(const std::string& text);

std::string ObservedBodyName(ObservedBody b);  ///< "earth" | "moon" | "larger"

}  // namespace lincov
