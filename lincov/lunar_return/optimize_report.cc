#include "lincov/lunar_return/optimize_report.h"

#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lincov/lunar_return/config_loader.h"
#include "lincov/lunar_return/lunar_return.h"
#include "lincov/lunar_return/results_json.h"
#include "reports/atomic_file.h"
#include "reports/html_report.h"

namespace lincov {
namespace {

std::string FileName(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

/// "5.5, 33, 53" h.
std::string CorrectionTimes(const ScheduleConfig& s) {
  std::string out;
  for (std::size_t i = 0; i < s.corrections.size(); ++i) {
    out += fmt::format("{}{:.3f}", i > 0 ? ", " : "", s.corrections[i].time_h);
  }
  return out;
}

/// The blocks of a schedule beyond the problem's scenario file (the added block), or "none".
std::string BlocksText(const ScheduleConfig& s) {
  std::string out;
  for (std::size_t i = 0; i < s.observations.size(); ++i) {
    const ObservationBlock& b = s.observations[i];
    out += fmt::format("{}{} x {:.3f} h from {:.3f} h ({})", i > 0 ? "; " : "", b.count, b.step_h,
                       b.start_h, ObservedBodyName(b.body));
  }
  return out;
}

nlohmann::json ScheduleJson(const ScheduleConfig& s) {
  nlohmann::json obs = nlohmann::json::array();
  for (const ObservationBlock& b : s.observations) {
    obs.push_back({{"start_h", b.start_h},
                   {"step_h", b.step_h},
                   {"count", b.count},
                   {"body", ObservedBodyName(b.body)}});
  }
  nlohmann::json corr = nlohmann::json::array();
  for (const CorrectionConfig& cc : s.corrections) corr.push_back(cc.time_h);
  return {{"observations", obs}, {"corrections_h", corr}};
}

nlohmann::json EvaluationJson(const Evaluation& e) {
  nlohmann::json cases = nlohmann::json::array();
  for (const CaseEvaluation& c : e.cases) {
    cases.push_back({{"id", c.id},
                     {"total_rms_mps", c.total_rms_mps},
                     {"final_rms_mps", c.final_rms_mps},
                     {"perigee_altitude_rms_km_linear", c.perigee_altitude_rms_km},
                     {"crossrange_rms_km_linear", c.crossrange_rms_km},
                     {"landing_time_rms_s_linear", c.landing_time_rms_s}});
  }
  return {{"ok", e.ok},
          {"error", e.error},
          {"objective_mps", e.objective_mps},
          {"max_violation", e.max_violation},
          {"feasible", e.feasible()},
          {"g", e.g},
          {"cases", cases}};
}

}  // namespace

std::vector<ConfirmedSchedule> ConfirmSchedules(const OptimizeConfig& p, const OptimizeResult& r,
                                                const RunContext& context) {
  std::vector<std::pair<std::string, ScheduleConfig>> todo;
  if (r.found) todo.emplace_back("optimum", r.optimal_schedule);
  for (const SeedEvaluation& s : r.seeds) todo.emplace_back(FileName(s.path), s.schedule);
  std::vector<ConfirmedSchedule> out;
  for (const auto& [label, schedule] : todo) {
    ConfirmedSchedule cs;
    cs.label = label;
    cs.config = ConfigWithSchedule(p, schedule, p.scenario.name + " (" + label + ")");
    std::vector<CaseConfig> cases;
    for (const WeightedCase& wc : p.cases) {
      for (const CaseConfig& c : cs.config.cases) {
        if (c.id == wc.id) cases.push_back(c);
      }
    }
    cs.config.cases = cases;
    const LunarReturnScenario sc = BuildLunarReturn(cs.config);
    cs.results = RunLunarReturn(sc, context);
    out.push_back(std::move(cs));
  }
  return out;
}

std::string OptimalConfigYaml(const OptimizeConfig& p, const OptimizeResult& r) {
  std::ostringstream head;
  head << "# Written by `lincov optimize " << p.source_path << "`: the scenario " << p.scenario_path
       << " with the optimal schedule\n# (law " << p.law << ", objective "
       << fmt::format("{:.6f}", r.optimal_evaluation.objective_mps)
       << " m/s). Run it with: lincov run THIS_FILE\n";
  return head.str() +
         DumpScenarioConfig(ConfigWithSchedule(
             p, r.optimal_schedule, "Optimized schedule (lincov optimize " + p.source_path + ")"));
}

reports::Table SchedulesTable(const OptimizeConfig& p, const OptimizeResult& r) {
  reports::Table t;
  t.id = "schedules";
  t.title = fmt::format("Optimal and seed schedules, law {}: linearized terminal statistics",
                        p.law == "fls" ? "FLS" : "FTA");
  t.stub_header = "Schedule";
  t.columns = {{"Corrections", "h", 0},
               {"Observation blocks", "", 0},
               {"Objective", "m/s", 4},
               {"Max violation", "", 6},
               {"Feasible", "", 0}};
  for (const WeightedCase& wc : p.cases) {
    const std::string g = "Case " + wc.id;
    t.columns.push_back({"Total correction", "m/s", 4, g});
    t.columns.push_back({"Final correction", "m/s", 4, g});
    t.columns.push_back({"RMS perigee altitude", "km", 4, g});
    t.columns.push_back({"RMS crossrange", "km", 3, g});
    t.columns.push_back({"RMS landing time", "s", 2, g});
  }
  auto add = [&](const std::string& label, const ScheduleConfig& s, const Evaluation& e) {
    std::vector<reports::Cell> cells = {CorrectionTimes(s), BlocksText(s), e.objective_mps,
                                        e.max_violation, std::string(e.feasible() ? "yes" : "no")};
    for (std::size_t i = 0; i < p.cases.size(); ++i) {
      if (i < e.cases.size()) {
        const CaseEvaluation& c = e.cases[i];
        for (double v : {c.total_rms_mps, c.final_rms_mps, c.perigee_altitude_rms_km,
                         c.crossrange_rms_km, c.landing_time_rms_s}) {
          cells.emplace_back(v);
        }
      } else {
        cells.resize(cells.size() + 5);
      }
    }
    t.AddRow(label, std::move(cells));
  };
  if (r.found) add("optimum", r.optimal_schedule, r.optimal_evaluation);
  for (const SeedEvaluation& s : r.seeds) add(FileName(s.path), s.schedule, s.evaluation);
  std::string limits;
  if (p.constraints.perigee_altitude_rms_km) {
    limits +=
        fmt::format(" RMS perigee altitude <= {} km;", *p.constraints.perigee_altitude_rms_km);
  }
  if (p.constraints.crossrange_rms_km) {
    limits += fmt::format(" RMS crossrange <= {} km;", *p.constraints.crossrange_rms_km);
  }
  if (p.constraints.landing_time_rms_s) {
    limits += fmt::format(" RMS landing time <= {} s;", *p.constraints.landing_time_rms_s);
  }
  t.notes.push_back(fmt::format(
      "Scenario {}. Objective: sum of weight x total RMS velocity correction. Constraints:{} "
      "final correction >= {} h before entry; every event before entry. Statistics: linearized "
      "sqrt(J W J^T) from W just after the final correction (the 'linear' columns of Tables IV, "
      "V, VII; FLS landing time with the (C13) adjustment). Seeds are evaluated as written, in "
      "the same model (the problem's scenario). Observations after the final correction change "
      "none of these figures (no correction uses them).{}",
      p.scenario_path, limits, p.constraints.final_correction_before_entry_h,
      r.found ? "" : " No run ended feasible: the row 'optimum' is missing."));
  return t;
}

reports::Table ParetoTable(const OptimizeConfig& p, const OptimizeResult& r) {
  reports::Table t;
  t.id = "pareto";
  t.title = "Pareto front: least total RMS correction for each RMS perigee-altitude limit";
  t.stub_header = "Point";
  t.columns = {
      {"Perigee-altitude limit", "km", 3}, {"Feasible", "", 0},     {"Objective", "m/s", 4},
      {"RMS perigee altitude", "km", 4},   {"Corrections", "h", 0}, {"Observation blocks", "", 0}};
  for (std::size_t i = 0; i < r.pareto.size(); ++i) {
    const ParetoPoint& q = r.pareto[i];
    const ScheduleConfig s = ScheduleAt(p, q.point);
    t.AddRow(
        std::to_string(i + 1),
        {q.perigee_limit_km, std::string(q.feasible ? "yes" : "no"), q.evaluation.objective_mps,
         q.evaluation.cases.empty()
             ? reports::Cell{}
             : reports::Cell{q.evaluation.cases.front().perigee_altitude_rms_km},
         CorrectionTimes(s), BlocksText(s)});
  }
  t.notes.push_back(
      "One COBYLA run per limit and main run, from the main run's best point; "
      "each point is the best of all evaluations of all runs under its limit (so the front is "
      "monotone). The other constraints as in the main problem. Perigee altitude of the "
      "first objective case, linearized.");
  return t;
}

reports::Table RunsTable(const OptimizeConfig& p, const OptimizeResult& r) {
  reports::Table t;
  t.id = "runs";
  t.title = "Optimizer trace: the local COBYLA runs";
  t.stub_header = "Run";
  t.columns = {{"Discrete values; start", "", 0},
               {"Evaluations", "", 0},
               {"NLopt result", "", 0},
               {"Start objective", "m/s", 4},
               {"Best objective", "m/s", 4},
               {"Best max violation", "", 6},
               {"Feasible", "", 0}};
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    const LocalRun& run = r.runs[i];
    t.AddRow(std::to_string(i + 1),
             {run.label, static_cast<double>(run.evaluations), run.nlopt_result,
              run.trace.empty() ? reports::Cell{}
                                : reports::Cell{run.trace.front().evaluation.objective_mps},
              run.best_evaluation.objective_mps, run.best_evaluation.max_violation,
              std::string(run.best_evaluation.feasible() ? "yes" : "no")});
  }
  t.notes.push_back(fmt::format(
      "{} evaluations in all (each: re-timed events, a new STM table, the engine for {} "
      "case(s), the entry Jacobian). Every evaluation is in trace.csv. Continuous variables: {}.",
      r.total_evaluations(), p.cases.size(), [&] {
        std::string s;
        for (const ContinuousVariable& v : p.continuous) {
          s += fmt::format("{}{} in [{}, {}] h", s.empty() ? "" : ", ", v.key.text, v.min, v.max);
        }
        return s;
      }()));
  return t;
}

std::vector<reports::Table> ConfirmedTables(const std::vector<ConfirmedSchedule>& confirmed) {
  // One LunarReturnResults whose "cases" are (case, schedule) pairs, so the report's own Tables
  // II and IV-VII put the schedules side by side.
  LunarReturnResults all;
  if (!confirmed.empty()) {
    for (std::size_t k = 0; k < confirmed.front().results.cases.size(); ++k) {
      for (const ConfirmedSchedule& cs : confirmed) {
        CaseResult cr = cs.results.cases[k];
        cr.config.id = cr.config.id + ", " + cs.label;
        all.cases.push_back(std::move(cr));
      }
    }
  }
  std::vector<reports::Table> tables = {TableII(all), TableIV(all), TableV(all), TableVI(all),
                                        TableVII(all)};
  for (reports::Table& t : tables) {
    t.id = "confirmed_" + t.id;
    t.notes.push_back(
        "Full runs (lincov run) of each schedule on the objective cases: rows 'CASE, SCHEDULE'. "
        "Tables IV-VII: App. D Monte Carlo RMS with its 95 % interval and the linear value.");
  }
  return tables;
}

reports::Figure ParetoFigure(const OptimizeConfig& p, const OptimizeResult& r) {
  reports::Figure f;
  f.name = "pareto";
  f.title = fmt::format("Case {}, {}: least total RMS correction vs RMS perigee-altitude error",
                        p.cases.front().id, p.law == "fls" ? "FLS" : "FTA");
  f.x = {"RMS perigee-altitude error (linearized)", "km"};
  f.y = {"Total RMS velocity correction (objective)", "m/s"};
  reports::Series front{"Pareto front (optimizer)", {}, {}, reports::SeriesStyle::kLinesPoints};
  for (const ParetoPoint& q : r.pareto) {
    if (!q.feasible || q.evaluation.cases.empty()) continue;
    front.x.push_back(q.evaluation.cases.front().perigee_altitude_rms_km);
    front.y.push_back(q.evaluation.objective_mps);
  }
  if (!front.x.empty()) f.series.push_back(front);
  auto point = [&](const std::string& name, const Evaluation& e) {
    if (!e.ok || e.cases.empty()) return;
    f.series.push_back({name,
                        {e.cases.front().perigee_altitude_rms_km},
                        {e.objective_mps},
                        reports::SeriesStyle::kPoints});
  };
  if (r.found) point("optimum", r.optimal_evaluation);
  for (const SeedEvaluation& s : r.seeds) point(FileName(s.path), s.evaluation);
  return f;
}

std::string TraceCsv(const OptimizeConfig& p, const OptimizeResult& r) {
  std::string out = "run,evaluation";
  for (const ContinuousVariable& v : p.continuous) out += "," + v.key.text;
  for (const DiscreteVariable& v : p.discrete) out += "," + v.key.text + " (value index)";
  out += ",objective_mps,max_violation,ok\n";
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    for (const TraceEntry& e : r.runs[i].trace) {
      out += fmt::format("{},{}", i + 1, e.number);
      for (double x : e.point.x) out += fmt::format(",{}", x);
      for (int k : e.point.choice) out += fmt::format(",{}", k);
      out += fmt::format(",{},{},{}\n", e.evaluation.objective_mps, e.evaluation.max_violation,
                         e.evaluation.ok ? 1 : 0);
    }
  }
  return out;
}

std::string OptimizeJson(const OptimizeConfig& p, const OptimizeResult& r,
                         const std::vector<ConfirmedSchedule>& confirmed) {
  nlohmann::json j;
  j["problem"] = p.source_path;
  j["scenario"] = p.scenario_path;
  j["law"] = p.law;
  j["found"] = r.found;
  j["total_evaluations"] = r.total_evaluations();
  if (r.found) {
    j["optimum"] = {{"schedule", ScheduleJson(r.optimal_schedule)},
                    {"x", r.optimum.x},
                    {"evaluation", EvaluationJson(r.optimal_evaluation)}};
  }
  nlohmann::json seeds = nlohmann::json::array();
  for (const SeedEvaluation& s : r.seeds) {
    seeds.push_back({{"path", s.path},
                     {"schedule", ScheduleJson(s.schedule)},
                     {"evaluation", EvaluationJson(s.evaluation)}});
  }
  j["seeds"] = seeds;
  nlohmann::json front = nlohmann::json::array();
  for (const ParetoPoint& q : r.pareto) {
    front.push_back({{"perigee_limit_km", q.perigee_limit_km},
                     {"feasible", q.feasible},
                     {"schedule", ScheduleJson(ScheduleAt(p, q.point))},
                     {"evaluation", EvaluationJson(q.evaluation)}});
  }
  j["pareto"] = front;
  nlohmann::json runs = nlohmann::json::array();
  for (const LocalRun& run : r.runs) {
    runs.push_back({{"label", run.label},
                    {"evaluations", run.evaluations},
                    {"nlopt_result", run.nlopt_result},
                    {"best", EvaluationJson(run.best_evaluation)}});
  }
  j["runs"] = runs;
  nlohmann::json conf = nlohmann::json::array();
  for (const ConfirmedSchedule& cs : confirmed) {
    nlohmann::json cj;
    cj["label"] = cs.label;
    nlohmann::json cases = nlohmann::json::array();
    for (const CaseResult& cr : cs.results.cases) {
      const LawResult& law = p.law == "fls" ? cr.fls : cr.fta;
      cases.push_back(
          {{"id", cr.config.id},
           {"total_rms_mps", law.total_rms_mps},
           {"perigee_altitude_rms_km", law.entry.perigee_altitude_rms_km},
           {"perigee_altitude_rms_km_ci95",
            {law.entry.perigee_altitude_rms_km_ci95.first,
             law.entry.perigee_altitude_rms_km_ci95.second}},
           {"perigee_altitude_rms_km_linear", law.entry.perigee_altitude_rms_km_linear}});
    }
    cj["cases"] = cases;
    conf.push_back(cj);
  }
  j["confirmed"] = conf;
  return DumpJson(j);
}

void WriteOptimizeReport(const std::filesystem::path& dir, const OptimizeConfig& p,
                         const OptimizeResult& r, const std::vector<ConfirmedSchedule>& confirmed,
                         const ReportOptions& options) {
  std::vector<reports::Table> tables = {SchedulesTable(p, r)};
  for (reports::Table& t : ConfirmedTables(confirmed)) tables.push_back(std::move(t));
  tables.push_back(ParetoTable(p, r));
  tables.push_back(RunsTable(p, r));
  std::vector<reports::Figure> figures;
  {
    reports::Figure f = ParetoFigure(p, r);
    if (!f.series.empty()) figures.push_back(std::move(f));
  }
  std::vector<ReportFile> files;
  const std::vector<std::string> svgs = RenderSvgs(figures, options);
  for (std::size_t i = 0; i < figures.size(); ++i) {
    files.emplace_back("figures/" + figures[i].name + ".svg", svgs[i]);
  }
  if (options.formats.md) files.emplace_back("optimize.md", reports::ToMarkdown(tables));
  if (options.formats.csv) files.emplace_back("optimize.csv", reports::ToCsv(tables));
  if (options.formats.tex) files.emplace_back("optimize.tex", reports::ToLatexDocument(tables));
  if (options.formats.json) files.emplace_back("optimize.json", OptimizeJson(p, r, confirmed));
  if (r.found) files.emplace_back("optimal.yaml", OptimalConfigYaml(p, r));
  files.emplace_back("trace.csv", TraceCsv(p, r));
  reports::HtmlReport page;
  page.title = "lincov optimize: " + p.scenario.name;
  reports::KeyValueList kv;
  kv.items.emplace_back("Problem file", p.source_path);
  kv.items.emplace_back("Scenario", p.scenario_path);
  kv.items.emplace_back("Law", p.law);
  kv.items.emplace_back("Evaluations", std::to_string(r.total_evaluations()));
  kv.items.emplace_back("Optimum found", r.found ? "yes (optimal.yaml: run it with lincov run)"
                                                 : "no feasible point");
  page.sections.push_back({"Optimization", {kv}});
  reports::Section ts{"Tables", {}};
  for (const reports::Table& t : tables) ts.blocks.push_back(t);
  page.sections.push_back(std::move(ts));
  if (!figures.empty()) {
    reports::Section fs{"Figures", {}};
    for (const reports::Figure& f : figures)
      fs.blocks.push_back(reports::SvgFigureRef(f.name, f.title));
    page.sections.push_back(std::move(fs));
  }
  files.emplace_back("index.html", reports::RenderHtml(page));
  WriteReportFiles(dir.string(), files, options.cancel);
}

}  // namespace lincov
