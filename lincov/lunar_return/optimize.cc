#include "lincov/lunar_return/optimize.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>

#include "lincov/engine/covariance_map.h"
#include "lincov/engine/engine.h"
#include "lincov/lunar_return/entry_phase.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/sampling/parallel_for.h"
#include "lincov/sampling/progress_bar.h"
#include "lincov/scenario/report_writer.h"  // Interrupted, CheckCancel
#include "models/constants.h"

namespace lincov {
namespace c = lincov::constants;
namespace {

constexpr double kKmsToMps = c::kMetersPerKm;
/// COBYLA's initial step, as a fraction of each variable's range (variables are scaled to
/// [0, 1]): large enough to see the constraint's slope, small enough to stay in the start's
/// basin.
constexpr double kInitialStepFraction = 0.1;
/// The initial step of the second pass from the best point (see RunLocal).
constexpr double kRestartStepFraction = 0.02;
/// The objective of a schedule that cannot be evaluated (m/s): far above any total correction
/// of seed 001 (tens of m/s at k_sigma = 100), so COBYLA steps back; its constraints are set to
/// kFailedViolation.
constexpr double kFailedObjectiveMps = 1e6;
constexpr double kFailedViolation = 1e3;
/// The relative objective change at which a run stops (besides xtol_h and max_evaluations).
constexpr double kFtolRel = 1e-8;

std::string FileStem(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

std::string NloptResultName(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "SUCCESS";
    case nlopt::STOPVAL_REACHED:
      return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED:
      return "FTOL_REACHED";
    case nlopt::XTOL_REACHED:
      return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED:
      return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED:
      return "MAXTIME_REACHED";
    case nlopt::ROUNDOFF_LIMITED:
      return "ROUNDOFF_LIMITED";
    case nlopt::FORCED_STOP:
      return "FORCED_STOP";
    default:
      return fmt::format("NLOPT_{}", static_cast<int>(r));
  }
}

/// True if a is better than b: feasible beats infeasible; among feasible the lower objective;
/// among infeasible the smaller violation. Ties keep b (the earlier).
bool Better(const Evaluation& a, const Evaluation& b) {
  if (a.feasible() != b.feasible()) return a.feasible();
  if (a.feasible()) return a.objective_mps < b.objective_mps;
  if (a.ok != b.ok) return a.ok;
  return a.max_violation < b.max_violation;
}

/// The number of constraint values per case before the schedule's two (see Evaluate).
std::size_t PerCaseConstraints(const OptimizeConfig& p, double perigee_limit_km) {
  return (perigee_limit_km > 0.0 ? 1 : 0) + (p.constraints.crossrange_rms_km ? 1 : 0) +
         (p.constraints.landing_time_rms_s ? 1 : 0);
}

}  // namespace

Evaluation Relimit(const OptimizeConfig& p, const Evaluation& e, double perigee_limit_km) {
  if (!e.ok || !(perigee_limit_km > 0.0) || e.perigee_limit_km == perigee_limit_km) return e;
  Evaluation r = e;
  const std::size_t per_case = PerCaseConstraints(p, e.perigee_limit_km);
  std::vector<double> g;
  for (std::size_t c = 0; c < e.cases.size(); ++c) {
    g.push_back(e.cases[c].perigee_altitude_rms_km / perigee_limit_km - 1.0);
    const std::size_t first = c * per_case + (e.perigee_limit_km > 0.0 ? 1 : 0);
    for (std::size_t k = first; k < (c + 1) * per_case; ++k) g.push_back(e.g[k]);
  }
  for (std::size_t k = e.cases.size() * per_case; k < e.g.size(); ++k) g.push_back(e.g[k]);
  r.g = std::move(g);
  r.perigee_limit_km = perigee_limit_km;
  r.max_violation = 0.0;
  for (double v : r.g) r.max_violation = std::max(r.max_violation, v);
  return r;
}

namespace {

/// The discrete combinations: mixed-radix enumeration, the first variable slowest.
std::vector<std::vector<int>> Combinations(const OptimizeConfig& p) {
  std::vector<std::vector<int>> out(1);
  for (const DiscreteVariable& v : p.discrete) {
    std::vector<std::vector<int>> next;
    for (const std::vector<int>& prefix : out) {
      for (int k = 0; k < static_cast<int>(v.size()); ++k) {
        std::vector<int> q = prefix;
        q.push_back(k);
        next.push_back(std::move(q));
      }
    }
    out = std::move(next);
  }
  return out;
}

std::string ChoiceLabel(const OptimizeConfig& p, const std::vector<int>& choice) {
  std::string s;
  for (std::size_t i = 0; i < p.discrete.size(); ++i) {
    const DiscreteVariable& v = p.discrete[i];
    const int k = choice[i];
    s += (i > 0 ? ", " : "") + v.key.text + "=" +
         (v.key.field == ScheduleField::kBlockCount ? std::to_string(v.counts[k])
                                                    : ObservedBodyName(v.bodies[k]));
  }
  return s.empty() ? "no discrete variables" : s;
}

/// One COBYLA run from `start` on `evaluator`, variables scaled to [0, 1].
LocalRun RunLocal(const OptimizeConfig& p, ScheduleEvaluator& evaluator, LocalRun run,
                  const std::atomic<bool>* cancel) {
  const std::size_t n = p.continuous.size();
  std::vector<double> lo(n), span(n);
  for (std::size_t i = 0; i < n; ++i) {
    lo[i] = p.continuous[i].min;
    span[i] = p.continuous[i].max - p.continuous[i].min;
  }
  auto unscale = [&](const std::vector<double>& u) {
    DecisionPoint q = run.start;
    for (std::size_t i = 0; i < n; ++i) q.x[i] = lo[i] + std::clamp(u[i], 0.0, 1.0) * span[i];
    return q;
  };
  // The constraint values of the last evaluated u (COBYLA asks for objective and constraints
  // at the same point, objective first): evaluate once per distinct u.
  std::vector<double> last_u;
  Evaluation last;
  bool have_best = false;
  auto evaluate = [&](const std::vector<double>& u) -> const Evaluation& {
    if (have_best && u == last_u) return last;
    CheckCancel(cancel);
    const DecisionPoint q = unscale(u);
    last = evaluator.Evaluate(q, run.perigee_limit_km);
    last_u = u;
    ++run.evaluations;
    run.trace.push_back({run.evaluations, q, last});
    if (!have_best || Better(last, run.best_evaluation)) {
      run.best = q;
      run.best_evaluation = last;
    }
    have_best = true;
    return last;
  };
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) {
    u[i] = std::clamp((run.start.x[i] - lo[i]) / span[i], 0.0, 1.0);
  }
  run.start = unscale(u);  // the clamped start, as evaluated
  // The number of constraints is that of any evaluation (fixed by the problem).
  const std::size_t m = evaluate(u).g.size();
  if (n == 0) {
    run.nlopt_result = "NO_CONTINUOUS_VARIABLES";
    return run;
  }
  nlopt::opt opt(nlopt::LN_COBYLA, static_cast<unsigned>(n));
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_initial_step(std::vector<double>(n, kInitialStepFraction));
  std::vector<double> xtol(n);
  for (std::size_t i = 0; i < n; ++i) xtol[i] = p.local.xtol_h / span[i];
  opt.set_xtol_abs(xtol);
  opt.set_ftol_rel(kFtolRel);
  opt.set_maxeval(p.local.max_evaluations);
  std::exception_ptr error;
  struct Data {
    decltype(evaluate)* f;
    std::exception_ptr* error;
    nlopt::opt* opt;
  } data{&evaluate, &error, &opt};
  opt.set_min_objective(
      [](unsigned nn, const double* x, double*, void* d) -> double {
        auto* dd = static_cast<Data*>(d);
        try {
          const Evaluation& e = (*dd->f)(std::vector<double>(x, x + nn));
          return e.ok ? e.objective_mps : kFailedObjectiveMps;
        } catch (...) {
          *dd->error = std::current_exception();
          dd->opt->force_stop();
          return kFailedObjectiveMps;
        }
      },
      &data);
  opt.add_inequality_mconstraint(
      [](unsigned mm, double* result, unsigned nn, const double* x, double*, void* d) {
        auto* dd = static_cast<Data*>(d);
        try {
          const Evaluation& e = (*dd->f)(std::vector<double>(x, x + nn));
          for (unsigned k = 0; k < mm; ++k) result[k] = e.ok ? e.g[k] : kFailedViolation;
        } catch (...) {
          *dd->error = std::current_exception();
          dd->opt->force_stop();
          for (unsigned k = 0; k < mm; ++k) result[k] = kFailedViolation;
        }
      },
      &data, std::vector<double>(m, 0.0));
  // Two passes: COBYLA from the start, then once more from the best point with a fresh
  // simplex (kRestartStepFraction): its trust region only shrinks, so a first pass that stopped
  // on a curved constraint boundary often ends short of the local minimum.
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      if (run.evaluations >= p.local.max_evaluations) break;
      for (std::size_t i = 0; i < n; ++i) u[i] = (run.best.x[i] - lo[i]) / span[i];
      opt.set_initial_step(std::vector<double>(n, kRestartStepFraction));
      opt.set_maxeval(p.local.max_evaluations - run.evaluations);
    }
    double f = 0.0;
    std::string result;
    try {
      result = NloptResultName(opt.optimize(u, f));
    } catch (const nlopt::forced_stop&) {
      result = "FORCED_STOP";
    } catch (const nlopt::roundoff_limited&) {
      result = "ROUNDOFF_LIMITED";
    }
    if (error) std::rethrow_exception(error);
    run.nlopt_result += (pass > 0 ? ", " : "") + result;
  }
  return run;
}

}  // namespace

int OptimizeResult::total_evaluations() const {
  int n = 0;
  for (const LocalRun& r : runs) n += r.evaluations;
  return n;
}

ScheduleConfig ScheduleAt(const OptimizeConfig& p, const DecisionPoint& q) {
  ScheduleConfig s = p.scenario.schedule;
  auto set = [&](const ScheduleKey& k, double v, int count, ObservedBody body) {
    switch (k.field) {
      case ScheduleField::kCorrectionTime:
        s.corrections[k.index].time_h = v;
        break;
      case ScheduleField::kBlockStart:
        s.observations[k.index].start_h = v;
        break;
      case ScheduleField::kBlockStep:
        s.observations[k.index].step_h = v;
        break;
      case ScheduleField::kBlockCount:
        s.observations[k.index].count = count;
        break;
      case ScheduleField::kBlockBody:
        s.observations[k.index].body = body;
        break;
    }
  };
  for (std::size_t i = 0; i < p.continuous.size(); ++i) {
    set(p.continuous[i].key, q.x[i], 0, ObservedBody::kLarger);
  }
  for (std::size_t i = 0; i < p.discrete.size(); ++i) {
    const DiscreteVariable& v = p.discrete[i];
    const int k = q.choice[i];
    if (v.key.field == ScheduleField::kBlockCount) {
      set(v.key, 0.0, v.counts[k], ObservedBody::kLarger);
    } else {
      set(v.key, 0.0, 0, v.bodies[k]);
    }
  }
  std::vector<ObservationBlock> kept;
  for (const ObservationBlock& b : s.observations) {
    if (b.count > 0) kept.push_back(b);
  }
  s.observations = std::move(kept);
  // Correction numbers follow time order (BuildSchedule); keep the list sorted as the config
  // schema requires of a file.
  std::stable_sort(
      s.corrections.begin(), s.corrections.end(),
      [](const CorrectionConfig& a, const CorrectionConfig& b) { return a.time_h < b.time_h; });
  return s;
}

DecisionPoint PointOfSchedule(const OptimizeConfig& p, const ScheduleConfig& s, bool* exact) {
  if (exact != nullptr) *exact = true;
  const ScheduleConfig& tmpl = p.scenario.schedule;
  auto block = [&](int index) -> ObservationBlock {
    if (index < static_cast<int>(s.observations.size())) return s.observations[index];
    ObservationBlock b = tmpl.observations[index];  // absent in the seed: count 0
    b.count = 0;
    return b;
  };
  DecisionPoint q;
  for (const ContinuousVariable& v : p.continuous) {
    const ScheduleKey& k = v.key;
    double x = 0.0;
    if (k.field == ScheduleField::kCorrectionTime) {
      x = s.corrections[k.index].time_h;
    } else {
      const ObservationBlock b = block(k.index);
      x = k.field == ScheduleField::kBlockStart ? b.start_h : b.step_h;
    }
    q.x.push_back(x);
  }
  for (const DiscreteVariable& v : p.discrete) {
    const ObservationBlock b = block(v.key.index);
    int best = 0;
    bool hit = false;
    for (int k = 0; k < static_cast<int>(v.size()); ++k) {
      if (v.key.field == ScheduleField::kBlockCount) {
        if (v.counts[k] == b.count) hit = true, best = k;
        if (!hit && std::abs(v.counts[k] - b.count) < std::abs(v.counts[best] - b.count)) best = k;
      } else if (!hit && v.bodies[k] == b.body) {
        hit = true;
        best = k;
      }
      if (hit) break;
    }
    if (!hit && exact != nullptr) *exact = false;
    q.choice.push_back(best);
  }
  return q;
}

ScheduleEvaluator::ScheduleEvaluator(const OptimizeConfig& problem)
    : problem_(problem), scenario_(BuildLunarReturn(problem.scenario)) {}

Evaluation ScheduleEvaluator::Evaluate(const ScheduleConfig& schedule, double perigee_limit_km) {
  Evaluation e;
  const OptimizeConfig& p = problem_;
  const double perigee_limit = perigee_limit_km > 0.0
                                   ? perigee_limit_km
                                   : p.constraints.perigee_altitude_rms_km.value_or(0.0);
  e.perigee_limit_km = perigee_limit;
  const double entry_h = p.scenario.reference.tei_to_entry_h;
  // Schedule constraints (computable without the engine).
  double final_h = 0.0;
  for (const CorrectionConfig& cc : schedule.corrections) final_h = std::max(final_h, cc.time_h);
  double last_event_h = final_h;
  for (const ObservationBlock& b : schedule.observations) {
    last_event_h = std::max(last_event_h, b.start_h + (b.count - 1) * b.step_h);
  }
  try {
    ApplySchedule(schedule, &scenario_);
    const LunarReturnScenario& sc = scenario_;
    const FixedTimeOfArrival fta(*sc.table, sc.t_perigee());
    const FixedLandingSite fls(*sc.table, sc.t_perigee(), sc.psi_p);
    const bool is_fls = p.law == "fls";
    const GuidanceLaw& law = is_fls ? static_cast<const GuidanceLaw&>(fls) : fta;
    const WUpdate w_update = is_fls ? sc.config.guidance.fls_w_update : WUpdate::kC4;
    for (const WeightedCase& wc : p.cases) {
      const CaseConfig* cs = nullptr;
      for (const CaseConfig& x : sc.config.cases) {
        if (x.id == wc.id) cs = &x;
      }
      const EngineResult r = RunCaseEngine(sc, *cs, law, w_update);
      CaseEvaluation ce;
      ce.id = wc.id;
      for (const CorrectionRecord& cr : r.corrections) ce.total_rms_mps += cr.rms_kms * kKmsToMps;
      if (r.corrections.empty()) throw std::invalid_argument("the schedule has no correction");
      const CorrectionRecord& last = r.corrections.back();
      ce.final_rms_mps = last.rms_kms * kKmsToMps;
      // Tables IV, V, VII linear values: W just after the final correction, J there.
      const Matrix46d J =
          EntryJacobian(last.t, sc.table->State(last.t), *sc.dynamics.earth, sc.spec.site);
      const Matrix4d s = MapCovariance(J, last.W_after.matrix);
      ce.perigee_altitude_rms_km = std::sqrt(std::max(s(0, 0), 0.0));
      ce.crossrange_rms_km = std::sqrt(std::max(s(1, 1), 0.0));
      double lt2 = std::max(s(3, 3), 0.0);
      if (is_fls) lt2 += r.zeta_total(2, 2);  // (C13) landing-time adjustment, s^2
      ce.landing_time_rms_s = std::sqrt(lt2);
      e.objective_mps += wc.weight * ce.total_rms_mps;
      if (perigee_limit > 0.0) e.g.push_back(ce.perigee_altitude_rms_km / perigee_limit - 1.0);
      if (p.constraints.crossrange_rms_km) {
        e.g.push_back(ce.crossrange_rms_km / *p.constraints.crossrange_rms_km - 1.0);
      }
      if (p.constraints.landing_time_rms_s) {
        e.g.push_back(ce.landing_time_rms_s / *p.constraints.landing_time_rms_s - 1.0);
      }
      e.cases.push_back(ce);
    }
    e.ok = true;
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception& ex) {
    e.ok = false;
    e.error = ex.what();
    e.objective_mps = kFailedObjectiveMps;
    // As many constraint values as a successful evaluation has.
    e.g.assign(PerCaseConstraints(p, perigee_limit) * p.cases.size(), kFailedViolation);
  }
  // Hours: (t_final - (t_entry - T)) and (t_last_event - t_entry), both <= 0.
  e.g.push_back(final_h - (entry_h - p.constraints.final_correction_before_entry_h));
  e.g.push_back(last_event_h - entry_h);
  e.max_violation = 0.0;
  for (double g : e.g) e.max_violation = std::max(e.max_violation, g);
  return e;
}

ScenarioConfig ConfigWithSchedule(const OptimizeConfig& p, const ScheduleConfig& schedule,
                                  const std::string& name) {
  ScenarioConfig cfg = p.scenario;
  cfg.schedule = schedule;
  cfg.name = name;
  return cfg;
}

OptimizeResult RunOptimize(const OptimizeConfig& p, const OptimizeOptions& options) {
  OptimizeResult out;
  out.problem = &p;
  const std::vector<std::vector<int>> combos = Combinations(p);
  // Starts: each seed's continuous values, then the middle of the box.
  std::vector<std::pair<std::string, std::vector<double>>> starts;
  for (std::size_t i = 0; i < p.seed_schedules.size(); ++i) {
    starts.emplace_back(FileStem(p.seed_paths[i]), PointOfSchedule(p, p.seed_schedules[i]).x);
  }
  {
    std::vector<double> mid;
    for (const ContinuousVariable& v : p.continuous) mid.push_back(0.5 * (v.min + v.max));
    starts.emplace_back("middle of the bounds", mid);
  }

  const int threads = std::max(1, options.threads);
  std::vector<LocalRun> main_runs;
  for (const std::vector<int>& combo : combos) {
    for (const auto& [label, x] : starts) {
      LocalRun r;
      r.label = ChoiceLabel(p, combo) + "; start " + label;
      r.start = {x, combo};
      r.perigee_limit_km = p.constraints.perigee_altitude_rms_km.value_or(0.0);
      main_runs.push_back(std::move(r));
    }
  }
  const int pareto_points = options.pareto ? p.pareto.points : 0;
  const int n_seeds = static_cast<int>(p.seed_schedules.size());
  const int total_runs = n_seeds + static_cast<int>(main_runs.size()) +
                         pareto_points * static_cast<int>(main_runs.size());
  ProgressBar bar("optimize: local runs", options.progress_bar, total_runs);

  // One evaluator per worker (ParallelFor's static stride: worker w takes w, w + workers, ...).
  std::vector<std::unique_ptr<ScheduleEvaluator>> evaluators;
  auto run_all = [&](std::vector<LocalRun>& runs) {
    const int n = static_cast<int>(runs.size());
    const int workers = std::max(1, std::min(threads, n));
    while (static_cast<int>(evaluators.size()) < workers) {
      evaluators.push_back(std::make_unique<ScheduleEvaluator>(p));
    }
    ParallelFor(n, workers, [&](int i) {
      runs[i] = RunLocal(p, *evaluators[i % workers], std::move(runs[i]), options.cancel);
      bar.Tick();
    });
  };

  // The seed schedules as written, in the problem's model.
  {
    if (evaluators.empty()) evaluators.push_back(std::make_unique<ScheduleEvaluator>(p));
    for (int i = 0; i < n_seeds; ++i) {
      CheckCancel(options.cancel);
      out.seeds.push_back(
          {p.seed_paths[i], p.seed_schedules[i], evaluators[0]->Evaluate(p.seed_schedules[i])});
      bar.Tick();
    }
  }

  run_all(main_runs);
  const double main_limit = p.constraints.perigee_altitude_rms_km.value_or(0.0);
  // The best evaluation of `runs` under `limit` and its point.
  auto best_of = [&](const std::vector<const LocalRun*>& runs, double limit, DecisionPoint* at) {
    Evaluation best;
    bool have = false;
    for (const LocalRun* r : runs) {
      for (const TraceEntry& t : r->trace) {
        const Evaluation e = Relimit(p, t.evaluation, limit);
        if (!have || Better(e, best)) {
          best = e;
          *at = t.point;
          have = true;
        }
      }
    }
    return best;
  };
  // Pareto: per limit, one run from every main run's best point.
  std::vector<LocalRun> pareto_runs;
  for (int k = 0; k < pareto_points; ++k) {
    const double limit =
        pareto_points == 1
            ? p.pareto.min_km
            : p.pareto.min_km + (p.pareto.max_km - p.pareto.min_km) * k / (pareto_points - 1);
    for (std::size_t i = 0; i < main_runs.size(); ++i) {
      LocalRun r;
      r.label = fmt::format("pareto {:.4g} km: from main run {}", limit, i + 1);
      r.start = main_runs[i].best;
      r.perigee_limit_km = limit;
      r.pareto_index = k;
      pareto_runs.push_back(std::move(r));
    }
  }
  run_all(pareto_runs);
  // Every evaluated schedule of every run is a candidate: one feasible for a limit is feasible
  // for any looser one, so the optimum and each front point are the best evaluation over all
  // runs under that limit (the front is monotone by construction; ties: the first in run and
  // evaluation order).
  std::vector<const LocalRun*> all;
  for (const LocalRun& r : main_runs) all.push_back(&r);
  for (const LocalRun& r : pareto_runs) all.push_back(&r);
  {
    DecisionPoint at;
    out.optimal_evaluation = best_of(all, main_limit, &at);
    out.found = out.optimal_evaluation.feasible();
    out.optimum = at;
    out.optimal_schedule = ScheduleAt(p, at);
  }
  for (int k = 0; k < pareto_points; ++k) {
    DecisionPoint at;
    const double limit = pareto_runs[k * main_runs.size()].perigee_limit_km;
    const Evaluation e = best_of(all, limit, &at);
    out.pareto.push_back({limit, e.feasible(), at, e});
  }
  bar.Finish();
  out.runs = std::move(main_runs);
  out.runs.insert(out.runs.end(), std::make_move_iterator(pareto_runs.begin()),
                  std::make_move_iterator(pareto_runs.end()));
  return out;
}

}  // namespace lincov
