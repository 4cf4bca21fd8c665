// Wall and CPU time of the linear covariance tool against the whole-flight Monte Carlo that
// validates it (issue 6 item 2):
//   (a) one STM table over the reference (state + 36 variational equations, every event a node)
//   (b) the engine for one case and law (RunLinearCovariance, case 1b), and the augmented-state
//       engine on the same case (RunAugmentedCovariance with 6 and 15 states)
//   (c) RunLunarReturn: 8 cases x 2 laws with the entry phase (App. D, 1000 samples per law)
//   (d) one validation sample (both laws) and RunValidation of 1000 samples (case 1b)
// and the growth of (a), (b) and (d) with the number of observations (40, 400, 4000);
//   (e) the circumlunar linear analysis, one Monte Carlo sample, 1000 samples (1 and 2 threads);
//   (g) the lunar return's augmented transition (transition/error_state_transition.h) with no
//       error states and with ten (biases, GM of the Earth and Moon, the Moon's position,
//       Gauss-Markov accelerations) and a white acceleration;
//   (f) one App. D landing evaluation (analytic two-body step and landing model), its parts (the
//       Kepler step, the landing model, the site direction) and the seeding of one sample's
//       random stream.
//
// Run (Release):
//   build/bench/lincov_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// docs/performance.md has the measured numbers.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lincov/circumlunar/circumlunar_monte_carlo.h"
#include "lincov/engine/augmented_engine.h"
#include "lincov/engine/engine.h"
#include "lincov/engine/guidance_law.h"
#include "lincov/engine/stm_table_transition.h"
#include "lincov/lunar_return/augmented_setup.h"
#include "lincov/lunar_return/config_loader.h"
#include "lincov/lunar_return/entry_phase.h"
#include "lincov/lunar_return/lunar_return.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/lunar_return/validation.h"
#include "models/constants.h"
#include "models/kepler.h"
#include "models/landing.h"
#include "transition/circumlunar_reference.h"

namespace lincov {
namespace {

const std::string kConfig = std::string(LINCOV_SOURCE_DIR) + "/configs/mclean1966.yaml";

/// The shipped scenario with `observations` observations (0: as shipped, 34), spread over the
/// shipped blocks' spans (0.5-5.0 h, 24-32 h, 34-48 h) in the proportion 3 : 3 : 4.
const LunarReturnScenario& Scenario(int observations) {
  static std::map<int, std::unique_ptr<LunarReturnScenario>> cache;
  auto& slot = cache[observations];
  if (!slot) {
    ScenarioConfig cfg = LoadScenarioConfig(kConfig);
    if (observations > 0) {
      const int counts[3] = {3 * observations / 10, 3 * observations / 10,
                             observations - 6 * (observations / 10)};
      for (int b = 0; b < 3; ++b) {
        ObservationBlock& blk = cfg.schedule.observations[b];
        const double span = blk.step_h * (blk.count - 1);
        blk.count = counts[b];
        blk.step_h = span / (counts[b] - 1);
      }
    }
    slot = std::make_unique<LunarReturnScenario>(BuildLunarReturn(cfg));
  }
  return *slot;
}

const CaseConfig& Case(const LunarReturnScenario& sc, const std::string& id) {
  for (const CaseConfig& c : sc.config.cases) {
    if (c.id == id) return c;
  }
  throw std::invalid_argument("no case " + id);
}

std::vector<double> Nodes(const LunarReturnScenario& sc) {
  std::vector<double> nodes;
  for (const Event& e : sc.events) nodes.push_back(e.t);
  nodes.push_back(sc.reference.entry_time);
  nodes.push_back(sc.reference.perigee_time);
  return nodes;
}

// (a) One STM table over the reference.
void BM_StmTable(benchmark::State& state) {
  const LunarReturnScenario& sc = Scenario(static_cast<int>(state.range(0)));
  const std::vector<double> nodes = Nodes(sc);
  for (auto _ : state) {
    transition::StmTable table(*sc.dynamics.propagator, sc.t_tei(), sc.reference.tei_state, nodes);
    benchmark::DoNotOptimize(table.Segment(0));
  }
  state.counters["observations"] = static_cast<double>(sc.measurements.size());
}
BENCHMARK(BM_StmTable)->Arg(0)->Arg(40)->Arg(400)->Arg(4000)->Unit(benchmark::kMillisecond);

// (g) The augmented transition of the shipped schedule: range(0) error states, 0 or 10 (and then a
// white acceleration as well): angle biases (Gauss-Markov, per angle, 2 states; constant, per
// instrument, 1), GM of the Earth and of the Moon, the Moon's position (3), a Gauss-Markov
// acceleration (3).
AugmentationConfig BenchAugmentation(int states) {
  AugmentationConfig a;
  if (states == 0) return a;
  const auto entry = [&a](const std::string& name, ErrorStateType type, ErrorProcess process) {
    ErrorStateConfig e;
    e.name = name;
    e.type = type;
    e.process = process;
    e.sigma = e.sigma_design = 1.0;
    e.psd = e.psd_design = 1e-14;
    e.tau_s = 2.0 * constants::kSecondsPerHour;
    a.error_states.push_back(e);
    return &a.error_states.back();
  };
  entry("angle bias", ErrorStateType::kMeasurementBias, ErrorProcess::kGaussMarkov)
      ->measurements = {"subtense", "declination"};
  ErrorStateConfig* sextant =
      entry("sextant bias", ErrorStateType::kMeasurementBias, ErrorProcess::kConstant);
  sextant->measurements = {"right_ascension", "declination"};
  sextant->per_instrument = true;
  entry("GM of the Earth", ErrorStateType::kConsiderParameter, ErrorProcess::kConstant)->parameter =
      ConsiderParameter::kGmEarth;
  entry("GM of the Moon", ErrorStateType::kConsiderParameter, ErrorProcess::kConstant)->parameter =
      ConsiderParameter::kGmMoon;
  entry("Moon position", ErrorStateType::kConsiderParameter, ErrorProcess::kConstant)->parameter =
      ConsiderParameter::kMoonPosition;
  entry("outgassing", ErrorStateType::kAcceleration, ErrorProcess::kGaussMarkov);
  entry("unmodeled acceleration", ErrorStateType::kAcceleration, ErrorProcess::kWhite);
  return a;
}

void BM_LunarAugmentedTransition(benchmark::State& state) {
  const LunarReturnScenario& sc = Scenario(0);
  const AugmentationConfig a = BenchAugmentation(static_cast<int>(state.range(0)));
  long steps = 0;
  int n = 0;
  for (auto _ : state) {
    const auto t = BuildLunarAugmentedTransition(sc, a);
    steps = t->dynamics().steps();
    n = t->size();
    benchmark::DoNotOptimize(t->dynamics().Segment(0));
  }
  state.counters["states"] = n;
  state.counters["rk_steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_LunarAugmentedTransition)->Arg(0)->Arg(10)->Unit(benchmark::kMillisecond);

// (b) The engine for one case (1b) and one law (FTA).
void BM_Engine(benchmark::State& state) {
  const LunarReturnScenario& sc = Scenario(static_cast<int>(state.range(0)));
  const FixedTimeOfArrival fta(*sc.table, sc.t_perigee());
  const EngineSetup setup = MakeEngineSetup(sc, Case(sc, "1b"), WUpdate::kC4);
  for (auto _ : state) {
    EngineResult r = RunLinearCovariance(setup, fta);
    benchmark::DoNotOptimize(r.W_end.matrix);
  }
  state.counters["observations"] = static_cast<double>(sc.measurements.size());
}
BENCHMARK(BM_Engine)->Arg(0)->Arg(40)->Arg(400)->Arg(4000)->Unit(benchmark::kMicrosecond);

// (b') The augmented-state engine (RunAugmentedCovariance) on the same case and law: range(0)
// the truth's states (6: the lunar return without error states, FromEngineSetup, the numbers of
// BM_Engine's run with CorrectionMeasurement::kCorrelated; 15: with 9 error states), range(1)
// 1 to compute the error budget by source as well. The 15-state system: three constant angle
// biases (considered; H's bias columns I), three constant accelerations (estimated; their effect
// on the trajectory Phi(t2, t1) [0; I] (t2 - t1), the impulse approximation: a cost model, not a
// physical one) and three constant parameters without effect (considered): the cost of the size.
class BenchAugmentedTransition final : public AugmentedTransition {
 public:
  explicit BenchAugmentedTransition(const transition::StmTable& t) : t_(t) {}
  int size() const override { return 15; }
  Eigen::MatrixXd Phi(double t2, double t1) const override {
    Eigen::MatrixXd p = Eigen::MatrixXd::Identity(15, 15);
    const Matrix6d phi = t_.Phi(t2, t1);
    p.topLeftCorner<6, 6>() = phi;
    p.block<6, 3>(0, 9) = phi.rightCols<3>() * (t2 - t1);
    return p;
  }

 private:
  const transition::StmTable& t_;
};

void BM_AugmentedEngine(benchmark::State& state) {
  const LunarReturnScenario& sc = Scenario(0);
  const FixedTimeOfArrival fta(*sc.table, sc.t_perigee());
  EngineSetup six = MakeEngineSetup(sc, Case(sc, "1b"), WUpdate::kC4);
  six.correction_measurement = CorrectionMeasurement::kCorrelated;
  const StmTableTransition table_transition(*sc.table);
  const BenchAugmentedTransition augmented(*sc.table);
  AugmentedSetup setup = FromEngineSetup(six, table_transition);
  if (state.range(0) == 15) {
    setup.transition = &augmented;
    const FilterTreatment kinds[3] = {FilterTreatment::kConsidered, FilterTreatment::kEstimated,
                                      FilterTreatment::kConsidered};
    for (int i = 0; i < 9; ++i) setup.model.error_states.push_back({"p", "p", "-", kinds[i / 3]});
    Eigen::MatrixXd x0 = Eigen::MatrixXd::Zero(15, 15);
    x0.topLeftCorner<6, 6>() = six.W0;
    Eigen::MatrixXd p0 = Eigen::MatrixXd::Zero(15, 15);
    p0.diagonal().tail<9>() << Eigen::Vector3d::Constant(
        std::pow(5.0 * constants::kArcsecToRad, 2)),
        Eigen::Vector3d::Constant(1e-20), Eigen::Vector3d::Constant(1.0);
    setup.model.initial = {{"injection", x0}, {"parameters", p0}};
    setup.model.P0_design = x0 + p0;
    for (AugmentedObservation& o : setup.observations) {
      o.H.conservativeResize(3, 15);
      o.H.rightCols<12>().setZero();
      o.H.block<3, 3>(0, 6).setIdentity();
    }
  }
  setup.error_budget = state.range(1) != 0;
  for (auto _ : state) {
    AugmentedResult r = RunAugmentedCovariance(setup, fta);
    benchmark::DoNotOptimize(r.engine.W_end.matrix);
  }
  state.counters["states"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_AugmentedEngine)
    ->Args({6, 0})
    ->Args({15, 0})
    ->Args({6, 1})
    ->Args({15, 1})
    ->Unit(benchmark::kMicrosecond);

// BM_Engine with CorrectionMeasurement::kCorrelated (the 12x12 joint), what the 6-state augmented
// run computes.
void BM_EngineCorrelated(benchmark::State& state) {
  const LunarReturnScenario& sc = Scenario(0);
  const FixedTimeOfArrival fta(*sc.table, sc.t_perigee());
  EngineSetup setup = MakeEngineSetup(sc, Case(sc, "1b"), WUpdate::kC4);
  setup.correction_measurement = CorrectionMeasurement::kCorrelated;
  for (auto _ : state) {
    EngineResult r = RunLinearCovariance(setup, fta);
    benchmark::DoNotOptimize(r.W_end.matrix);
  }
}
BENCHMARK(BM_EngineCorrelated)->Unit(benchmark::kMicrosecond);

// (c) The whole run: 8 cases x 2 laws with the entry phase, on 1 and 2 threads.
void BM_RunLunarReturn(benchmark::State& state) {
  const LunarReturnScenario& sc = Scenario(0);
  for (auto _ : state) {
    LunarReturnResults r = RunLunarReturn(sc, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(r.cases.front().fta.total_rms_mps);
  }
}
BENCHMARK(BM_RunLunarReturn)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// (d) One whole-flight Monte Carlo sample (both laws, case 1b).
void BM_ValidationSample(benchmark::State& state) {
  const LunarReturnScenario& sc = Scenario(static_cast<int>(state.range(0)));
  const ValidationSetup setup = BuildValidationSetup(sc, "1b");
  std::uint64_t i = 0;
  for (auto _ : state) {
    ValidationSample s = RunValidationSample(sc, setup, 1, i++);
    benchmark::DoNotOptimize(s.fta.correction_kms.data());
  }
  state.counters["observations"] = static_cast<double>(sc.measurements.size());
}
BENCHMARK(BM_ValidationSample)->Arg(0)->Arg(40)->Arg(400)->Arg(4000)->Unit(benchmark::kMillisecond);

// (d) RunValidation of 1000 samples, case 1b, on 1 and 2 threads (linear results precomputed).
void BM_Validation1000(benchmark::State& state) {
  const LunarReturnScenario& sc = Scenario(0);
  static const LunarReturnResults linear = RunLunarReturn(sc, 1);
  ValidationOptions opt;
  opt.case_id = "1b";
  opt.samples = 1000;
  opt.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    ValidationReport r = RunValidation(sc, opt, &linear);
    benchmark::DoNotOptimize(r.figures.front().monte_carlo);
  }
}
BENCHMARK(BM_Validation1000)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// (f) One App. D landing evaluation (issue 15): the analytic two-body step to r = 6500 km
// (models::TimeToRadius + PropagateKepler) and the landing model, from a dispersed state just
// after the final correction of case 1b (x_ref + F z, the entry Monte Carlo's sample; the 1000
// z are drawn before timing, as RunEntryMonteCarlo does through StandardDraws), its two parts
// (the Kepler step alone, the landing model alone from the entry states), the site direction,
// and the cost of seeding one sample's stream, which StandardDraws pays once per (seed, samples).
struct LandingBench {
  double t{0.0};                ///< the final correction, TDB s
  std::vector<Vector6d> x;      ///< dispersed states at t that reach entry
  std::vector<double> dt;       ///< their times to entry, s
  std::vector<Vector6d> entry;  ///< their entry states
};
const LandingBench& Landing() {
  static const LandingBench b = [] {
    const LunarReturnScenario& sc = Scenario(0);
    LandingBench l;
    for (const Event& e : sc.events) l.t = e.kind == EventKind::kCorrection ? e.t : l.t;
    const Vector6d x_ref = sc.table->State(l.t);
    Matrix6d f = Matrix6d::Zero();
    f.diagonal() << 10.0, 10.0, 10.0, 1e-3, 1e-3, 1e-3;  // km, km/s: the size of W_3's dispersion
    for (const Vector6d& z : *StandardDraws(1965, 1000)) {
      const Vector6d x = x_ref + f * z;
      const EntryLanding e = LandingFromState(l.t, x, *sc.dynamics.earth, sc.spec.site);
      if (!e.ok) continue;
      l.x.push_back(x);
      l.dt.push_back(e.time_to_entry_s);
      l.entry.push_back(e.entry_state);
    }
    return l;
  }();
  return b;
}

void BM_LandingFromState(benchmark::State& state) {
  const LunarReturnScenario& sc = Scenario(0);
  const LandingBench& l = Landing();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(LandingFromState(l.t, l.x[i], *sc.dynamics.earth, sc.spec.site));
    i = (i + 1) % l.x.size();
  }
}
BENCHMARK(BM_LandingFromState)->Unit(benchmark::kMicrosecond);

/// Arg 0: UniversalSolver::kBracketedNewton (the references' solver), 1: kLaguerreConway (App. D).
void BM_KeplerToEntry(benchmark::State& state) {
  const LandingBench& l = Landing();
  const models::UniversalSolver solver = state.range(0) == 0
                                             ? models::UniversalSolver::kBracketedNewton
                                             : models::UniversalSolver::kLaguerreConway;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(models::PropagateKepler(l.x[i], l.dt[i], constants::kGmEarth, solver));
    i = (i + 1) % l.x.size();
  }
}
BENCHMARK(BM_KeplerToEntry)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_EvaluateLanding(benchmark::State& state) {
  const LunarReturnScenario& sc = Scenario(0);
  const LandingBench& l = Landing();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        models::EvaluateLanding(l.t + l.dt[i], l.entry[i], *sc.dynamics.earth, sc.spec.site));
    i = (i + 1) % l.x.size();
  }
}
BENCHMARK(BM_EvaluateLanding)->Unit(benchmark::kMicrosecond);

void BM_SiteUnitGcrs(benchmark::State& state) {
  const LunarReturnScenario& sc = Scenario(0);
  double t = sc.reference.landing_time;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sc.dynamics.earth->SiteUnitGcrs(sc.spec.site, t));
    t += 1.0;
  }
}
BENCHMARK(BM_SiteUnitGcrs)->Unit(benchmark::kNanosecond);

void BM_StandardDraw(benchmark::State& state) {
  std::uint64_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(StandardDraw(1965, i++));
}
BENCHMARK(BM_StandardDraw)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace lincov

namespace lincov {
namespace {

// (e) The circumlunar scenario (seed 000): the linear analysis of one procedure (sighting plan
// given), one whole-flight Monte Carlo sample with the nonlinear laws and the EKF, and the
// 1000-sample Monte Carlo of one procedure.
const std::string kCircumlunarConfig = std::string(LINCOV_SOURCE_DIR) + "/configs/levine1963.yaml";

struct CircumlunarBench {
  CircumlunarScenario s;
  InitialCovariances ic;
  std::vector<Sighting> plan;
  CircumlunarLinear linear;
};
const CircumlunarBench& Circumlunar() {
  static const CircumlunarBench b = [] {
    CircumlunarBench x{
        BuildCircumlunarScenario(LoadCircumlunarConfig(kCircumlunarConfig)), {}, {}, {}};
    x.ic = CircumlunarInitialCovariances(x.s);
    x.plan = PlanSightings(x.s, x.ic);
    x.linear = AnalyseCircumlunarLinear(x.s, "3", x.ic, x.plan);
    return x;
  }();
  return b;
}

void BM_CircumlunarLinear(benchmark::State& state) {
  const CircumlunarBench& b = Circumlunar();
  for (auto _ : state) {
    benchmark::DoNotOptimize(AnalyseCircumlunarLinear(b.s, "3", b.ic, b.plan));
  }
}
BENCHMARK(BM_CircumlunarLinear)->Unit(benchmark::kMillisecond);

void BM_CircumlunarSample(benchmark::State& state) {
  const CircumlunarBench& b = Circumlunar();
  std::uint64_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(FlyCircumlunarSample(b.s, "3", b.ic, b.plan, b.linear, 1963, i++));
  }
}
BENCHMARK(BM_CircumlunarSample)->Unit(benchmark::kMillisecond);

// The reference's targeting (transition::TargetCircumlunar): Arg(0) the scenario's own geometry
// from scratch (what `lincov run` does first, serially), Arg(1) a geometry-study point (alpha0
// 50 deg instead of 43.9) started from the scenario's steps 1-2, as the study's points are.
void BM_CircumlunarTargeting(benchmark::State& state) {
  const CircumlunarBench& b = Circumlunar();
  transition::CircumlunarSpec spec = b.s.spec;
  const bool from_start = state.range(0) != 0;
  constexpr double kStudyAlpha0Rad = 50.0 * constants::kDegToRad;
  if (from_start) spec.perigee_to_site_angle_rad = kStudyAlpha0Rad;
  for (auto _ : state) {
    benchmark::DoNotOptimize(transition::TargetCircumlunar(
        spec, b.s.dynamics, from_start ? &b.s.reference.start : nullptr));
  }
}
BENCHMARK(BM_CircumlunarTargeting)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

constexpr long kSecondsInADay = 86400;

// The Moon and the Sun for one right-hand side: two separate Position calls
// against one Positions pass (one segment look-up for both; the same bits).
void BM_EphemerisMoonThenSun(benchmark::State& state) {
  const CircumlunarBench& b = Circumlunar();
  const models::EphemerisTable& eph = *b.s.dynamics.ephemeris;
  const double t0 = b.s.reference.tli_time;
  long i = 0;
  for (auto _ : state) {
    const double t = t0 + static_cast<double>(i++ % kSecondsInADay);  // within the flight
    benchmark::DoNotOptimize(eph.Position(models::Body::kMoon, t));
    benchmark::DoNotOptimize(eph.Position(models::Body::kSun, t));
  }
}
BENCHMARK(BM_EphemerisMoonThenSun);

void BM_EphemerisPositions(benchmark::State& state) {
  const CircumlunarBench& b = Circumlunar();
  const models::EphemerisTable& eph = *b.s.dynamics.ephemeris;
  const double t0 = b.s.reference.tli_time;
  long i = 0;
  Vector3d moon, sun;
  for (auto _ : state) {
    const double t = t0 + static_cast<double>(i++ % kSecondsInADay);
    eph.Positions(t, &moon, &sun);
    benchmark::DoNotOptimize(moon);
    benchmark::DoNotOptimize(sun);
  }
}
BENCHMARK(BM_EphemerisPositions);

// One improved-perigee law evaluation at point 4 (integration to perigee, ~2.3 days, and the
// event's refinement): in a flight (4-ulp events) and as the linear analysis evaluates it (events
// to their last bits: 100 refinement trials at 1960s epochs).
void BM_CircumlunarPerigeeLaw(benchmark::State& state) {
  const CircumlunarBench& b = Circumlunar();
  const bool exact = state.range(0) != 0;
  const double t = b.s.point_times[3];
  const Vector6d x = b.linear.nominal.state_after[2];
  const Vector6d x4 = b.s.dynamics.propagator->Propagate(b.s.point_times[2], x, t);
  for (auto _ : state) {
    benchmark::DoNotOptimize(CircumlunarCorrection(b.s, "3", 3, t, x4, nullptr, exact));
  }
}
BENCHMARK(BM_CircumlunarPerigeeLaw)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_CircumlunarMonteCarlo1000(benchmark::State& state) {
  const CircumlunarBench& b = Circumlunar();
  RunContext context;
  context.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        RunCircumlunarMonteCarlo(b.s, "3", b.ic, b.plan, b.linear, 1000, 1963, context));
  }
}
BENCHMARK(BM_CircumlunarMonteCarlo1000)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace lincov

BENCHMARK_MAIN();
