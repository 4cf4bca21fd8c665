#pragma once
// `lincov optimize` (issue 18): the cheapest schedule of observations and corrections that meets
// a terminal accuracy. The problem is an OptimizeConfig (optimize_config.h).
//
// One evaluation (ScheduleEvaluator::Evaluate) sets the variables into the template schedule,
// re-times the events and rebuilds the STM table on the scenario's reference (ApplySchedule, no
// re-targeting), runs the engine (lincov/engine/engine.h) for the law on each objective case,
// and forms the linearized terminal statistics sigma_k = sqrt((J W J^T)_kk) from the dispersion
// W just after the final correction and J = EntryJacobian (lincov/entry_phase.h) at it: exactly
// the "linear" values of Tables IV, V and VII (FLS landing time: root sum square with the (C13)
// landing-time adjustment, as Table VII's total).
//
// Search. Continuous variables: NLopt COBYLA (Powell's derivative-free method with linear
// approximations of objective and constraints on a simplex, inequality constraints handled
// directly, no randomness). Chosen over SLSQP because each evaluation integrates the STM table
// afresh: finite-difference gradients would cost n + 1 evaluations per step and their error
// (integrator tolerance ~1e-12 relative, the Jacobian's 1e-5) is amplified near active
// constraints, and over AUGLAG because with a handful of variables and 1-5 constraints a
// penalty outer loop only multiplies the evaluations. Variables are scaled to [0, 1] of their
// bounds; initial step 0.1. Discrete variables (counts, bodies): every combination of their
// values is enumerated, each with one COBYLA run from every start (each seed schedule's values,
// clamped to the bounds, then the middle of the box). Each run makes a second COBYLA pass from
// its best point with a small fresh simplex (the first pass's trust region only shrinks).
//
// Constraints (each g <= 0): sigma/limit - 1 for each statistic limit and case; (t_final -
// (t_entry - T)) / 1 h for the final correction; (t_last_event - t_entry) / 1 h for the schedule.
// A point is feasible if every g <= kFeasibilityTolerance.
//
// Pareto front: for each of pareto.points perigee-altitude limits, one COBYLA run from the best
// point of every main run (each combination and start). The optimum and every front point are the
// best of ALL evaluations (main and Pareto runs) under their limit (Relimit): a schedule that
// meets a tighter limit meets every looser one, so the front is monotone by construction.
//
// Determinism: runs are independent, each with its own result slot, executed over `threads`
// workers each owning a ScheduleEvaluator built from the same config (identical scenarios);
// results are merged in run order, so the output does not depend on the thread count.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lincov/lunar_return/lunar_return.h"
#include "lincov/lunar_return/optimize_config.h"

namespace lincov {

/// A constraint value g counts as met if g <= this (relative for the statistics: 1e-6 of the
/// limit, 3.6 ms for the schedule; COBYLA ends on the boundary of an active constraint to
/// within its final trust radius, which xtol_h bounds).
inline constexpr double kFeasibilityTolerance = 1e-6;

/// A point of the search: continuous values (h, in OptimizeConfig::continuous order) and the
/// index of each discrete variable's value.
struct DecisionPoint {
  std::vector<double> x;
  std::vector<int> choice;
};

/// The linearized terminal statistics and the corrections of one case.
struct CaseEvaluation {
  std::string id;
  double total_rms_mps{0.0};
  double final_rms_mps{0.0};
  double perigee_altitude_rms_km{0.0};  ///< sqrt(J W J^T)_00
  double crossrange_rms_km{0.0};        ///< sqrt(J W J^T)_11
  double landing_time_rms_s{0.0};       ///< Table VII total, linear
};

struct Evaluation {
  bool ok{false};
  std::string error;          ///< why the schedule could not be evaluated (then ok is false)
  double objective_mps{0.0};  ///< sum of weight x total RMS correction
  std::vector<CaseEvaluation> cases;
  std::vector<double> g;         ///< constraint values, <= 0 met (see the file comment)
  double max_violation{0.0};     ///< max(0, max g)
  double perigee_limit_km{0.0};  ///< the perigee-altitude limit of g (0: none)
  bool feasible() const { return ok && max_violation <= kFeasibilityTolerance; }
};

/// `e` with its perigee-altitude constraints re-formed for another limit (> 0; the same
/// statistics, the other constraints unchanged): a schedule's feasibility for any limit.
Evaluation Relimit(const OptimizeConfig& problem, const Evaluation& e, double perigee_limit_km);

/// The template schedule with a point's values set; blocks with count 0 are dropped.
ScheduleConfig ScheduleAt(const OptimizeConfig& problem, const DecisionPoint& p);

/// A seed schedule as a decision point (its values of the variables; a block the seed lacks has
/// count 0, and that block's continuous values are the template's). Discrete values that are not
/// among a variable's values map to the nearest listed count / the first body; `exact` is set
/// false then.
DecisionPoint PointOfSchedule(const OptimizeConfig& problem, const ScheduleConfig& schedule,
                              bool* exact = nullptr);

/// Evaluates schedules on one scenario (built once: BuildLunarReturn of problem.scenario). Not
/// thread-safe: one evaluator per thread.
class ScheduleEvaluator {
 public:
  explicit ScheduleEvaluator(const OptimizeConfig& problem);
  /// The constraints of `problem` with the perigee-altitude limit replaced by `perigee_limit_km`
  /// if it is > 0 (the Pareto sweep).
  Evaluation Evaluate(const ScheduleConfig& schedule, double perigee_limit_km = 0.0);
  Evaluation Evaluate(const DecisionPoint& p, double perigee_limit_km = 0.0) {
    return Evaluate(ScheduleAt(problem_, p), perigee_limit_km);
  }
  const LunarReturnScenario& scenario() const { return scenario_; }

 private:
  const OptimizeConfig& problem_;
  LunarReturnScenario scenario_;
};

/// One NLopt evaluation in a run's trace.
struct TraceEntry {
  int number{0};  ///< 1-based within the run
  DecisionPoint point;
  Evaluation evaluation;  ///< under the run's perigee-altitude limit
};

/// One local COBYLA run.
struct LocalRun {
  std::string label;             ///< e.g. "main: count 8, start mclean1966_revised.yaml"
  double perigee_limit_km{0.0};  ///< the limit of this run
  int pareto_index{-1};          ///< -1: the main problem
  DecisionPoint start;
  DecisionPoint best;  ///< best feasible point seen (else the least violating)
  Evaluation best_evaluation;
  int evaluations{0};
  std::string nlopt_result;  ///< e.g. "XTOL_REACHED"
  std::vector<TraceEntry> trace;
};

/// A point of the Pareto front.
struct ParetoPoint {
  double perigee_limit_km{0.0};
  bool feasible{false};
  DecisionPoint point;
  Evaluation evaluation;
};

/// A seed schedule evaluated in the problem's model.
struct SeedEvaluation {
  std::string path;
  ScheduleConfig schedule;
  Evaluation evaluation;
};

struct OptimizeResult {
  const OptimizeConfig* problem{nullptr};
  std::vector<SeedEvaluation> seeds;
  std::vector<LocalRun> runs;  ///< main runs in order, then Pareto runs in order
  bool found{false};           ///< some run ended feasible
  DecisionPoint optimum;
  ScheduleConfig optimal_schedule;
  Evaluation optimal_evaluation;
  std::vector<ParetoPoint> pareto;
  int total_evaluations() const;
};

struct OptimizeOptions {
  int threads{1};
  const std::atomic<bool>* cancel{nullptr};  ///< checked in every evaluation
  bool progress_bar{false};                  ///< one tick per local run, stderr if a terminal
  bool pareto{true};                         ///< false: the main problem only
};

/// Runs the search (see the file comment).
/// @throws Interrupted if options.cancel became true; std::runtime_error if the scenario cannot
/// be built.
OptimizeResult RunOptimize(const OptimizeConfig& problem, const OptimizeOptions& options);

/// The scenario config of a schedule: problem.scenario (without added_observations' template
/// block when its count is 0) with `schedule` and `name`. DumpScenarioConfig of it is the ready
/// config file of the report.
ScenarioConfig ConfigWithSchedule(const OptimizeConfig& problem, const ScheduleConfig& schedule,
                                  const std::string& name);

}  // namespace lincov
