#pragma once
// The report directory of `lincov optimize` (issue 18): the optimal schedule and a ready config
// file of it, Tables II and IV-VII of the optimum beside the seed schedules (standard, revised)
// from full runs (RunLunarReturn with the App. D Monte Carlo) of the objective cases, the Pareto
// front of total RMS correction vs RMS perigee-altitude error (table and SVG figure, the seeds
// marked), and the optimizer's trace (one row per local run; every evaluation in trace.csv).
//
// The directory (WriteOptimizeReport, through reports::ReportDirectory: atomic, Ctrl-C leaves
// the previous report):
//   optimize.md / optimize.csv / optimize.tex   the tables (as formats say)
//   optimize.json                                optimum, seeds, Pareto front, runs
//   optimal.yaml                                 DumpScenarioConfig of the optimum: `lincov run` it
//   trace.csv                                    run,evaluation,x...,objective,violation,ok
//   figures/pareto.svg, index.html
#include <filesystem>
#include <string>
#include <vector>

#include "lincov/lunar_return/lunar_return_report.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/lunar_return/optimize.h"
#include "lincov/scenario/scenario.h"
#include "reports/figure.h"
#include "reports/table.h"

namespace lincov {

/// A schedule's full run: the problem's scenario restricted to the objective cases with the
/// schedule, and its results (Tables II-VII, App. D Monte Carlo).
struct ConfirmedSchedule {
  std::string label;  ///< "optimum" or the seed's file name
  ScenarioConfig config;
  LunarReturnResults results;
};

/// Full runs of the optimum (if found) then of every seed, in that order.
/// @throws Interrupted (context.cancel), std::runtime_error / std::invalid_argument of the run.
std::vector<ConfirmedSchedule> ConfirmSchedules(const OptimizeConfig& problem,
                                                const OptimizeResult& result,
                                                const RunContext& context);

/// The ready config of the optimum (DumpScenarioConfig, all the scenario's cases).
std::string OptimalConfigYaml(const OptimizeConfig& problem, const OptimizeResult& result);

/// Table "schedules": optimum and seeds: correction times, added block, objective, linear
/// terminal statistics of each objective case, feasibility.
reports::Table SchedulesTable(const OptimizeConfig& problem, const OptimizeResult& result);
/// Table "pareto": per perigee-altitude limit the least total correction and its schedule.
reports::Table ParetoTable(const OptimizeConfig& problem, const OptimizeResult& result);
/// Table "runs": per local run its start, evaluations, NLopt result, best objective, violation.
reports::Table RunsTable(const OptimizeConfig& problem, const OptimizeResult& result);
/// Tables II, IV, V, VI, VII over the confirmed schedules (rows "CASE, LABEL").
std::vector<reports::Table> ConfirmedTables(const std::vector<ConfirmedSchedule>& confirmed);
/// Figure "pareto": total RMS correction vs linear RMS perigee-altitude error of the front,
/// the seeds and the optimum as points.
reports::Figure ParetoFigure(const OptimizeConfig& problem, const OptimizeResult& result);
/// trace.csv: every evaluation of every run.
std::string TraceCsv(const OptimizeConfig& problem, const OptimizeResult& result);
std::string OptimizeJson(const OptimizeConfig& problem, const OptimizeResult& result,
                         const std::vector<ConfirmedSchedule>& confirmed);

/// Writes the directory (see the file comment). @throws as WriteSweepReport.
void WriteOptimizeReport(const std::filesystem::path& dir, const OptimizeConfig& problem,
                         const OptimizeResult& result,
                         const std::vector<ConfirmedSchedule>& confirmed,
                         const ReportOptions& options);

}  // namespace lincov
