// `lincov optimize` (lincov/lunar_return/optimize.h, optimize_config.h, optimize_report.h):
//  - a two-variable subproblem (final correction time x count of extra observations) against an
//    exhaustive grid of the same evaluator: the optimizer's best feasible value within 1 % of the
//    grid's best feasible value (the acceptance), and no better than the grid by more
//    than the grid's resolution allows;
//  - the evaluation against an independent path (BuildLunarReturn + RunLunarReturn of the
//    schedule's own config: targeting, STM table, engine, App. D tables): the same total RMS
//    correction and the same linearized perigee-altitude error;
//  - the saved optimal config (optimal.yaml), loaded and run, reproduces the optimizer's numbers;
//  - results independent of the thread count;
//  - bad problem files: FILE:LINE:COL key expected/found.
#include "lincov/lunar_return/optimize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "lincov/lunar_return/config_loader.h"
#include "lincov/lunar_return/lunar_return.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/lunar_return/optimize_config.h"
#include "lincov/lunar_return/optimize_report.h"

namespace lincov {
namespace {

namespace fs = std::filesystem;

/// The problem file written into a temporary directory with absolute paths to the shipped
/// scenario and seeds.
class ProblemFile {
 public:
  explicit ProblemFile(const std::string& body) {
    std::string tmpl = (fs::temp_directory_path() / "lincov-optimize-test-XXXXXX").string();
    dir_ = ::mkdtemp(tmpl.data());
    path_ = dir_ / "problem.yaml";
    std::ofstream(path_) << body;
  }
  ~ProblemFile() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path() const { return path_.string(); }

 private:
  fs::path dir_;
  fs::path path_;
};

std::string Abs(const char* p) { return fs::absolute(p).string(); }

/// The subproblem of the acceptance test: the final correction time (continuous) x the count of
/// added Earth observations at half-hour steps from 49 h (discrete), FLS case 1b, RMS perigee
/// altitude <= `limit_km`, the final correction at least 4.6 h before entry.
std::string TwoVariableProblem(double limit_km) {
  return "optimize:\n"
         "  scenario: " +
         Abs("configs/mclean1966.yaml") +
         "\n"
         "  seeds: [" +
         Abs("configs/mclean1966.yaml") + ", " + Abs("configs/mclean1966_revised.yaml") +
         "]\n"
         "  law: fls\n"
         "  cases: [{id: 1b, weight: 1.0}]\n"
         "  added_observations: {start_h: 49.0, step_h: 0.5, count: 8, body: earth}\n"
         "  continuous:\n"
         "    - {key: \"schedule.corrections[2].time_h\", min: 48.6, max: 53.0}\n"
         "  discrete:\n"
         "    - {key: \"schedule.observations[3].count\", values: [0, 2, 4, 6, 8]}\n"
         "  constraints: {perigee_altitude_rms_km: " +
         std::to_string(limit_km) +
         ", final_correction_before_entry_h: 4.6}\n"
         "  pareto: {perigee_altitude_rms_km_min: 1.5, perigee_altitude_rms_km_max: 2.5, "
         "points: 10}\n"
         "  local: {max_evaluations: 200, xtol_h: 0.001}\n";
}

TEST(ParseScheduleKey, AcceptsTheFiveFormsAndRefusesOthers) {
  EXPECT_EQ(ParseScheduleKey("schedule.corrections[2].time_h").field,
            ScheduleField::kCorrectionTime);
  EXPECT_EQ(ParseScheduleKey("schedule.corrections[2].time_h").index, 2);
  EXPECT_EQ(ParseScheduleKey("schedule.observations[3].start_h").field, ScheduleField::kBlockStart);
  EXPECT_EQ(ParseScheduleKey("schedule.observations[3].step_h").field, ScheduleField::kBlockStep);
  EXPECT_EQ(ParseScheduleKey("schedule.observations[0].count").field, ScheduleField::kBlockCount);
  EXPECT_EQ(ParseScheduleKey("schedule.observations[1].body").field, ScheduleField::kBlockBody);
  for (const char* bad : {"schedule.corrections[2]", "schedule.observations[x].count",
                          "errors.cutoff_sigma_mps", "schedule.corrections[1].start_h", ""}) {
    EXPECT_THROW(ParseScheduleKey(bad), std::invalid_argument) << bad;
  }
}

// The template with the revised schedule's values equals the revised schedule: PointOfSchedule
// and ScheduleAt are inverse on a seed, and the standard seed drops the added block (count 0).
TEST(ScheduleAt, SeedsRoundTrip) {
  const ProblemFile f(TwoVariableProblem(1.57));
  const OptimizeConfig p = LoadOptimizeConfig(f.path(), {});
  ASSERT_EQ(p.seed_schedules.size(), 2u);
  for (const ScheduleConfig& s : p.seed_schedules) {
    bool exact = false;
    const DecisionPoint q = PointOfSchedule(p, s, &exact);
    EXPECT_TRUE(exact);
    EXPECT_EQ(ScheduleAt(p, q), s);
  }
  EXPECT_EQ(p.seed_schedules[0].observations.size(), 3u);
  EXPECT_EQ(p.seed_schedules[1].observations.size(), 4u);
}

// The evaluator (ApplySchedule on one targeted scenario, engine, EntryJacobian) against the
// independent full path of the revised schedule's own config (LoadScenarioConfig,
// BuildLunarReturn: a second targeting; RunLunarReturn: both laws, App. D tables). Same
// arithmetic on the same inputs: 1e-9 relative allows only a different summation order of the
// targeting's iteration (measured: identical bits).
TEST(ScheduleEvaluator, MatchesAFullRunOfTheScheduleConfig) {
  const ProblemFile f(TwoVariableProblem(1.57));
  const OptimizeConfig p = LoadOptimizeConfig(f.path(), {});
  ScheduleEvaluator ev(p);
  const Evaluation e = ev.Evaluate(p.seed_schedules[1]);
  ASSERT_TRUE(e.ok) << e.error;
  ScenarioConfig cfg = LoadScenarioConfig("configs/mclean1966_revised.yaml", {"entry.samples=50"});
  const LunarReturnScenario sc = BuildLunarReturn(cfg);
  const LunarReturnResults res = RunLunarReturn(sc, 1);
  const CaseResult* c1b = nullptr;
  for (const CaseResult& cr : res.cases) {
    if (cr.config.id == "1b") c1b = &cr;
  }
  ASSERT_NE(c1b, nullptr);
  ASSERT_EQ(e.cases.size(), 1u);
  EXPECT_NEAR(e.cases[0].total_rms_mps, c1b->fls.total_rms_mps, 1e-9 * c1b->fls.total_rms_mps);
  EXPECT_NEAR(e.objective_mps, c1b->fls.total_rms_mps, 1e-9 * c1b->fls.total_rms_mps);
  EXPECT_NEAR(e.cases[0].final_rms_mps, c1b->fls.corrections_rms_mps.back(), 1e-9);
  EXPECT_NEAR(e.cases[0].perigee_altitude_rms_km, c1b->fls.entry.perigee_altitude_rms_km_linear,
              1e-9 * c1b->fls.entry.perigee_altitude_rms_km_linear);
  EXPECT_NEAR(e.cases[0].crossrange_rms_km, c1b->fls.entry.crossrange_rms_km_linear,
              1e-9 * c1b->fls.entry.crossrange_rms_km_linear);
  EXPECT_NEAR(e.cases[0].landing_time_rms_s, c1b->fls.entry.landing_time_total_rms_s_linear,
              1e-9 * c1b->fls.entry.landing_time_total_rms_s_linear);
  // Constraint values: perigee / limit - 1, then the two schedule constraints in hours (53 h is
  // exactly 4.6 h before entry at 57.6 h; the last event is the correction at 53 h).
  ASSERT_EQ(e.g.size(), 3u);
  EXPECT_DOUBLE_EQ(e.g[0], e.cases[0].perigee_altitude_rms_km / 1.57 - 1.0);
  EXPECT_NEAR(e.g[1], 53.0 - (57.6 - 4.6), 1e-12);
  EXPECT_NEAR(e.g[2], 53.0 - 57.6, 1e-12);
}

// Relimit (how the optimum and the Pareto points re-judge every evaluation under another limit)
// equals a fresh evaluation under that limit, with a crossrange constraint in the layout too, so
// a wrong index into the per-case constraint block would show.
TEST(Relimit, EqualsAFreshEvaluationUnderTheOtherLimit) {
  const ProblemFile f(TwoVariableProblem(1.57));
  const OptimizeConfig p =
      LoadOptimizeConfig(f.path(), {"optimize.constraints.crossrange_rms_km=1.2"});
  ScheduleEvaluator ev(p);
  const Evaluation e = ev.Evaluate(p.seed_schedules[1]);
  for (double limit : {1.4, 1.57, 2.0}) {
    const Evaluation fresh = ev.Evaluate(p.seed_schedules[1], limit);
    const Evaluation re = Relimit(p, e, limit);
    EXPECT_EQ(re.g, fresh.g) << limit;
    EXPECT_EQ(re.max_violation, fresh.max_violation) << limit;
    EXPECT_EQ(re.feasible(), fresh.feasible()) << limit;
  }
  // The revised schedule: 1.52 km meets 1.57 and 2.0, not 1.4.
  EXPECT_FALSE(Relimit(p, e, 1.4).feasible());
  EXPECT_TRUE(Relimit(p, e, 2.0).feasible());
}

// The acceptance test: the optimizer within 1 % of an exhaustive grid's best feasible value.
// The grid: every count x the final correction time at 0.02 h steps over its bounds (221
// points per count). The limit is chosen between the standard and the revised schedule's
// perigee-altitude errors so that the constraint is active (without it the cheapest schedule
// would be the earliest correction with no added observations).
TEST(RunOptimize, TwoVariableSubproblemMatchesAnExhaustiveGrid) {
  // First the seeds' values, to place the limit between them.
  double limit = 0.0;
  {
    const ProblemFile f(TwoVariableProblem(1.57));
    const OptimizeConfig p = LoadOptimizeConfig(f.path(), {});
    ScheduleEvaluator ev(p);
    const double standard = ev.Evaluate(p.seed_schedules[0]).cases.at(0).perigee_altitude_rms_km;
    const double revised = ev.Evaluate(p.seed_schedules[1]).cases.at(0).perigee_altitude_rms_km;
    ASSERT_LT(revised, standard);
    limit = 0.5 * (standard + revised);
  }
  const ProblemFile f(TwoVariableProblem(limit));
  const OptimizeConfig p = LoadOptimizeConfig(f.path(), {});
  ScheduleEvaluator ev(p);
  constexpr double kGridStepH = 0.02;
  double grid_best = std::numeric_limits<double>::infinity();
  int feasible_points = 0;
  for (int k = 0; k < static_cast<int>(p.discrete[0].counts.size()); ++k) {
    for (double t = p.continuous[0].min; t <= p.continuous[0].max + 1e-9; t += kGridStepH) {
      const Evaluation e = ev.Evaluate(DecisionPoint{{t}, {k}});
      if (e.feasible()) {
        ++feasible_points;
        grid_best = std::min(grid_best, e.objective_mps);
      }
    }
  }
  ASSERT_GT(feasible_points, 0);
  OptimizeOptions o;
  o.threads = 2;
  o.pareto = false;
  const OptimizeResult r = RunOptimize(p, o);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.optimal_evaluation.feasible());
  // Re-evaluated from its schedule: the same point (the reported value is not a stale one).
  const Evaluation again = ev.Evaluate(r.optimal_schedule);
  EXPECT_EQ(again.objective_mps, r.optimal_evaluation.objective_mps);
  EXPECT_TRUE(again.feasible());
  std::printf(
      "two-variable subproblem, limit %.4f km: grid best %.6f m/s (%d feasible of %zu "
      "points), optimizer %.6f m/s in %d evaluations\n",
      limit, grid_best, feasible_points,
      p.discrete[0].counts.size() *
          static_cast<std::size_t>(
              std::lround((p.continuous[0].max - p.continuous[0].min) / kGridStepH) + 1),
      r.optimal_evaluation.objective_mps, r.total_evaluations());
  // Within 1 % of the grid (the acceptance). Below the grid's best only by what the grid
  // step can miss: the optimizer may sit between grid points on the active constraint.
  EXPECT_LE(r.optimal_evaluation.objective_mps, 1.01 * grid_best);
  EXPECT_GE(r.optimal_evaluation.objective_mps, 0.99 * grid_best);
}

// Same problem, one and two threads: identical runs, traces and optimum.
TEST(RunOptimize, ResultsDoNotDependOnTheThreadCount) {
  const ProblemFile f(TwoVariableProblem(1.9));
  OptimizeConfig p = LoadOptimizeConfig(f.path(), {"optimize.pareto.points=3"});
  OptimizeOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  const OptimizeResult a = RunOptimize(p, o1);
  const OptimizeResult b = RunOptimize(p, o2);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    ASSERT_EQ(a.runs[i].trace.size(), b.runs[i].trace.size()) << i;
    for (std::size_t k = 0; k < a.runs[i].trace.size(); ++k) {
      EXPECT_EQ(a.runs[i].trace[k].point.x, b.runs[i].trace[k].point.x);
      EXPECT_EQ(a.runs[i].trace[k].evaluation.objective_mps,
                b.runs[i].trace[k].evaluation.objective_mps);
    }
  }
  EXPECT_EQ(TraceCsv(p, a), TraceCsv(p, b));
  EXPECT_EQ(OptimizeJson(p, a, {}), OptimizeJson(p, b, {}));
  ASSERT_EQ(a.pareto.size(), 3u);
}

// optimal.yaml, loaded and run like `lincov run`, reproduces the optimizer's total correction
// and linearized perigee-altitude error (same arithmetic: 1e-9 relative, see above).
TEST(RunOptimize, SavedOptimalConfigReproducesTheOptimum) {
  const ProblemFile f(TwoVariableProblem(1.9));
  const OptimizeConfig p = LoadOptimizeConfig(f.path(), {});
  OptimizeOptions o;
  o.threads = 2;
  o.pareto = false;
  const OptimizeResult r = RunOptimize(p, o);
  ASSERT_TRUE(r.found);
  const ScenarioConfig cfg =
      LoadScenarioConfigFromString(OptimalConfigYaml(p, r), "optimal.yaml", {"entry.samples=50"});
  EXPECT_EQ(cfg.schedule, r.optimal_schedule);
  const LunarReturnResults res = RunLunarReturn(BuildLunarReturn(cfg), 2);
  for (const CaseResult& cr : res.cases) {
    if (cr.config.id != "1b") continue;
    EXPECT_NEAR(cr.fls.total_rms_mps, r.optimal_evaluation.objective_mps,
                1e-9 * r.optimal_evaluation.objective_mps);
    EXPECT_NEAR(cr.fls.entry.perigee_altitude_rms_km_linear,
                r.optimal_evaluation.cases[0].perigee_altitude_rms_km, 1e-9);
    EXPECT_LE(cr.fls.entry.perigee_altitude_rms_km_linear, 1.9 * (1.0 + kFeasibilityTolerance));
  }
}

// Bad problem files: one line naming the file (or --set), the key, expected and found.
TEST(LoadOptimizeConfig, BadProblemsNameFileKeyExpectedFound) {
  const std::string good = TwoVariableProblem(1.57);
  struct Bad {
    std::string from, to, key, expected;
  };
  const std::vector<Bad> bads = {
      {"  law: fls\n", "  law: fsl\n", "optimize.law", "fls"},
      {"  law: fls\n", "  law: fls\n  lwa: 1\n", "optimize", "unknown key 'lwa'"},
      {"schedule.corrections[2].time_h", "schedule.corrections[5].time_h",
       "optimize.continuous[0].key", "expected an index below 3"},
      {"schedule.corrections[2].time_h", "schedule.correction[2].time_h",
       "optimize.continuous[0].key", "expected schedule.corrections[I].time_h"},
      {"schedule.observations[3].count", "schedule.observations[3].start_h",
       "optimize.discrete[0].key", "expected a discrete key"},
      {"min: 48.6, max: 53.0", "min: 53.0, max: 48.6", "optimize.continuous[0].max",
       "expected max > min"},
      {"{id: 1b, weight: 1.0}", "{id: 9z, weight: 1.0}", "optimize.cases[0].id",
       "expected a case id of the scenario"},
      {"{id: 1b, weight: 1.0}", "{id: 1b, weight: -1}", "optimize.cases[0].weight",
       "expected a number > 0"},
      {"values: [0, 2, 4, 6, 8]", "values: [0, -2]", "optimize.discrete[0].values[1]",
       "expected an integer in [0, 10000]"},
      {"start_h: 49.0, step_h", "start_h: 40.0, step_h", "optimize.added_observations.start_h",
       "expected a start after the scenario's last observation at 48 h"},
  };
  for (const Bad& b : bads) {
    std::string text = good;
    const auto pos = text.find(b.from);
    ASSERT_NE(pos, std::string::npos) << b.from;
    text.replace(pos, b.from.size(), b.to);
    const ProblemFile f(text);
    try {
      LoadOptimizeConfig(f.path(), {});
      ADD_FAILURE() << "accepted: " << b.to;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(f.path() + ":", 0), 0u) << what;
      EXPECT_NE(what.find(b.key), std::string::npos) << what;
      EXPECT_NE(what.find(b.expected), std::string::npos) << what;
    }
  }
  // A second variable on the same schedule value.
  {
    std::string text = good;
    const std::string line =
        "    - {key: \"schedule.corrections[2].time_h\", min: 48.6, max: 53.0}\n";
    text.replace(text.find(line), line.size(), line + line);
    const ProblemFile f(text);
    EXPECT_THROW(LoadOptimizeConfig(f.path(), {}), ConfigError);
  }
  // An override meets the same checks and names itself.
  const ProblemFile f(good);
  try {
    LoadOptimizeConfig(f.path(), {"optimize.constraints.perigee_altitude_rms_km=-1"});
    ADD_FAILURE() << "accepted a negative limit";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--set optimize.constraints.perigee_altitude_rms_km"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace lincov
