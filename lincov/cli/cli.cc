#include "lincov/cli/cli.h"

#include <fmt/format.h>
#include <signal.h>

#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <future>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "lincov/circumlunar/circumlunar_report.h"
#include "lincov/lunar_return/config_loader.h"
#include "lincov/lunar_return/lunar_return.h"
#include "lincov/lunar_return/lunar_return_report.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/mars_approach/mars_approach.h"
#include "lincov/lunar_return/oem_export.h"
#include "lincov/lunar_return/results_json.h"
#include "lincov/lunar_return/sweep.h"
#include "lincov/lunar_return/validation.h"
#include "models/constants.h"
#include "models/time_scales.h"
#include "reports/atomic_file.h"
#include "reports/figure.h"
#include "reports/oem.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
namespace fs = std::filesystem;

constexpr char kVersion[] = "lincov 0.1.0";
constexpr char kAllFormats[] = "md,csv,tex,json";
/// How often the main thread looks at the interrupt flag while results are computed.
constexpr std::chrono::milliseconds kInterruptPoll{20};

std::atomic<bool> g_interrupted{false};

extern "C" void OnSigint(int) { g_interrupted.store(true); }

/// Bad input found by the CLI itself (not the config loader): exit 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void ExitInterrupted() {
  std::fflush(stdout);
  std::fputs("lincov: interrupted\n", stderr);
  std::_Exit(kExitInterrupted);
}

/// Runs fn on a worker thread while the main thread polls the interrupt flag. Nothing is
/// written to disk while fn runs (results are computed in memory), so on SIGINT the process
/// can end at once with 130 without leaving anything behind.
template <typename F>
auto Interruptible(F fn) -> decltype(fn()) {
  std::packaged_task<decltype(fn())()> task(std::move(fn));
  auto result = task.get_future();
  std::thread worker(std::move(task));
  while (result.wait_for(kInterruptPoll) != std::future_status::ready) {
    if (g_interrupted.load()) ExitInterrupted();
  }
  worker.join();
  return result.get();  // rethrows fn's exception
}

/// -o DIR must be absent, an empty directory or a previous report (reports::ReportDirectory
/// refuses anything else); checked before any work so bad input fails fast.
void CheckOutputDirectory(const std::string& dir) {
  const fs::path p(dir);
  std::error_code ec;
  if (!fs::exists(p, ec)) return;
  if (!fs::is_directory(p, ec)) {
    throw UsageError(fmt::format("-o {}: expected a directory for the report, found a file", dir));
  }
  if (fs::is_empty(p, ec) || fs::exists(p / reports::kReportMarker, ec)) return;
  throw UsageError(fmt::format(
      "-o {}: expected a new or empty directory or a previous lincov report (with {}), found a "
      "directory with other files; choose another -o",
      dir, reports::kReportMarker));
}

void PrintTrajectory(const LunarReturnScenario& s) {
  const auto& r = s.reference;
  fmt::print("Reference trajectory: {}\n", s.config.name);
  fmt::print("  TEI              {} UTC  (TDB JD {:.6f})\n", models::TdbSecondsToIso(r.tei_time),
             c::kJ2000Jd + r.tei_time / c::kSecondsPerDay);
  fmt::print(
      "  parking orbit    {:.3f} km altitude, TEI speed {:.6f} km/s rel. Moon, angle {:.6f} rad\n",
      r.pericynthion_altitude_km, r.tei_speed_mci, r.tei_position_angle);
  fmt::print("  entry (6500 km)  {} UTC, {:.4f} h after TEI, speed {:.5f} km/s\n",
             models::TdbSecondsToIso(r.entry_time),
             (r.entry_time - r.tei_time) / c::kSecondsPerHour, r.entry_state.tail<3>().norm());
  fmt::print("  vacuum perigee   {:.4f} km altitude, {:.4f} h after TEI, V_p {:.5f} km/s\n",
             r.perigee_radius_km - c::kRadiusEarth,
             (r.perigee_time - r.tei_time) / c::kSecondsPerHour, r.perigee_speed);
  fmt::print("  landing          {} UTC at {:.4f} deg N {:.4f} deg E (D_L {:.4f} deg)\n",
             models::TdbSecondsToIso(r.landing_time),
             s.spec.site.geodetic_latitude_rad * c::kRadToDeg,
             s.spec.site.east_longitude_rad * c::kRadToDeg, r.landing_declination * c::kRadToDeg);
  fmt::print("  arrival params   phi {:.6f} rad, alpha {:.4f} deg, t_F {:.2f} s\n",
             r.entry_range_angle, r.azimuth * c::kRadToDeg, r.landing_time - r.entry_time);
  fmt::print("  Ceres            {}\n", r.ceres_report);
  fmt::print("  residuals (km)   {:.2e} {:.2e} {:.2e} {:.2e}\n", r.final_residual_km[0],
             r.final_residual_km[1], r.final_residual_km[2], r.final_residual_km[3]);
}

void PrintResults(const LunarReturnResults& res) {
  fmt::print("\nRMS velocity corrections, m/s (seed 001 Table II layout)\n");
  fmt::print("{:<5} {:>6} {:>5} {:>9} | {:>23} {:>7} | {:>23} {:>7} | {:>5}\n", "case", "k", "mech",
             "injection", "FTA corrections", "total", "FLS corrections", "total", "ratio");
  for (const auto& cr : res.cases) {
    fmt::print("{:<5} {:>6g} {:>5} {:>9} |", cr.config.id, cr.config.k_sigma,
               cr.config.mechanization_errors ? "std" : "none",
               cr.config.injection == InjectionKind::kStandard ? "standard" : "spherical");
    for (const LawResult* law : {&cr.fta, &cr.fls}) {
      std::string corr;
      for (double v : law->corrections_rms_mps) corr += fmt::format(" {:7.3f}", v);
      fmt::print("{:>24} {:>7.3f} |", corr, law->total_rms_mps);
    }
    fmt::print(" {:>5.3f}\n", cr.fls_to_fta_total_ratio);
  }
  fmt::print("\nRMS perigee altitude (Table IV), km: case FTA FLS\n");
  for (const auto& cr : res.cases) {
    fmt::print("{:<5} {:>7.2f} {:>7.2f}\n", cr.config.id, cr.fta.entry.perigee_altitude_rms_km,
               cr.fls.entry.perigee_altitude_rms_km);
  }
}

std::vector<std::string> WithSeed(std::vector<std::string> overrides,
                                  const std::optional<unsigned long long>& seed) {
  if (seed) overrides.push_back(fmt::format("entry.seed={}", *seed));
  return overrides;
}

ReportFormats FormatsOrUsage(const std::string& list) {
  try {
    return ParseReportFormats(list);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

/// Everything a `run` computes, in memory.
struct RunOutput {
  LunarReturnScenario scenario;
  LunarReturnResults results;
  std::optional<LunarReturnScenario> compare_scenario;
  std::optional<LunarReturnResults> compare_results;
};

struct Options {
  std::string config;
  std::vector<std::string> set;
  std::string json;
  std::string out_dir;
  std::string formats{kAllFormats};
  std::optional<unsigned long long> seed;
  int threads{1};
  std::string compare;
  std::string oem;
  double oem_step_s{600.0};
  std::vector<std::string> vary;
  std::string case_id;
  std::string oem_case{"1b"};
  std::string oem_law{"fls"};
  int samples{2000};
};

int DoTrajectory(const Options& o) {
  const LunarReturnScenario scenario =
      Interruptible([&] { return BuildLunarReturn(LoadScenarioConfig(o.config, o.set)); });
  PrintTrajectory(scenario);
  if (!o.json.empty()) {
    reports::WriteFileAtomically(o.json, DumpJson(TrajectoryJson(scenario)));
  }
  if (!o.oem.empty()) {
    OemOptions opt;
    opt.step_s = o.oem_step_s;
    reports::WriteFileAtomically(o.oem, reports::WriteOemKvn(ReferenceOem(scenario, opt)));
  }
  return kExitOk;
}

/// The config's `scenario:` key ("lunar_return" when absent or unreadable: the lunar-return
/// loader then reports the problem with its file:line:column message).
std::string ScenarioKind(const std::string& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (root.IsMap() && root["scenario"] && root["scenario"].IsScalar()) {
      return root["scenario"].as<std::string>();
    }
  } catch (const YAML::Exception&) {
  }
  return "lunar_return";
}

int DoRun(const Options& o) {
  const std::string kind = ScenarioKind(o.config);
  if (kind == "mars_approach") {
    CheckOutputDirectory(o.out_dir);
    return RunMarsApproachCommand(o.config, o.set, o.out_dir, o.json);
  }
  if (kind == "circumlunar") {
    CheckOutputDirectory(o.out_dir);
    return RunCircumlunarCommand(o.config, o.set, o.out_dir, o.json);
  }
  const ReportFormats formats = FormatsOrUsage(o.formats);
  CheckOutputDirectory(o.out_dir);
  const std::vector<std::string> overrides = WithSeed(o.set, o.seed);
  // Validate both configs before computing anything.
  const ScenarioConfig config = LoadScenarioConfig(o.config, overrides);
  std::optional<ScenarioConfig> compare_config;
  if (!o.compare.empty()) compare_config = LoadScenarioConfig(o.compare, overrides);
  RunOutput out = Interruptible([&] {
    RunOutput r{BuildLunarReturn(config), {}, std::nullopt, std::nullopt};
    r.results = RunLunarReturn(r.scenario, o.threads);
    if (compare_config) {
      r.compare_scenario.emplace(BuildLunarReturn(*compare_config));
      r.compare_results = RunLunarReturn(*r.compare_scenario, o.threads);
    }
    return r;
  });
  PrintTrajectory(out.scenario);
  PrintResults(out.results);
  ReportOptions ro;
  ro.formats = formats;
  ro.cancel = &g_interrupted;
  ro.threads = o.threads;
  if (out.compare_results) {
    ro.comparison =
        ScheduleComparison{fs::path(o.config).stem().string(), fs::path(o.compare).stem().string(),
                           &*out.compare_scenario, &*out.compare_results};
  }
  WriteLunarReturnReport(o.out_dir, out.scenario, out.results, ro);
  if (!o.json.empty()) {
    reports::WriteFileAtomically(o.json,
                                 ReportResultsJson(out.scenario, out.results, ro.comparison));
  }
  if (!o.oem.empty()) {
    // The reference with the W and P covariances of one case and law after each correction.
    const CaseResult* chosen = nullptr;
    for (const CaseResult& cr : out.results.cases) {
      if (cr.config.id == o.oem_case) chosen = &cr;
    }
    if (chosen == nullptr) {
      throw UsageError(
          fmt::format("--oem-case {}: expected one of the config's case ids", o.oem_case));
    }
    OemOptions opt;
    opt.step_s = o.oem_step_s;
    opt.covariances = o.oem_law == "fta" ? &chosen->fta.engine : &chosen->fls.engine;
    opt.covariance_label = fmt::format("case {} {}", o.oem_case, o.oem_law);
    reports::WriteFileAtomically(o.oem, reports::WriteOemKvn(ReferenceOem(out.scenario, opt)));
  }
  fmt::print("\nReport written to {}/ (open {}/index.html in a browser)\n", o.out_dir, o.out_dir);
  return kExitOk;
}

int DoValidate(const Options& o) {
  ValidationOptions v;
  if (!o.case_id.empty()) v.case_id = o.case_id;
  v.samples = o.samples;
  v.seed = o.seed.value_or(1);
  v.threads = o.threads;
  v.progress = true;
  v.cancel = &g_interrupted;
  return RunValidateCommand(o.config, o.set, v, o.json);
}

int DoSweep(const Options& o) {
  const ReportFormats formats = FormatsOrUsage(o.formats);
  CheckOutputDirectory(o.out_dir);
  std::vector<VarySpec> vary;
  for (const std::string& v : o.vary) vary.push_back(ParseVary(v));
  SweepOptions so;
  so.threads = o.threads;
  so.case_id = o.case_id;
  so.cancel = &g_interrupted;
  const std::vector<std::string> overrides = WithSeed(o.set, o.seed);
  const SweepResults res = Interruptible([&] { return RunSweep(o.config, overrides, vary, so); });
  ReportOptions ro;
  ro.formats = formats;
  ro.cancel = &g_interrupted;
  ro.threads = o.threads;
  WriteSweepReport(o.out_dir, res, ro);
  fmt::print("Sweep of {} points written to {}/ (open {}/index.html)\n", res.points.size(),
             o.out_dir, o.out_dir);
  if (res.failed_points() > 0) {
    for (std::size_t i = 0; i < res.points.size(); ++i) {
      if (res.points[i].error.empty()) continue;
      std::fprintf(stderr, "lincov: numerical failure at sweep point %zu (%s) of %d failed: %s\n",
                   i + 1, fmt::format("{}", fmt::join(res.points[i].point.overrides, " ")).c_str(),
                   res.failed_points(), res.points[i].error.c_str());
      break;
    }
    return kExitNumerical;
  }
  return kExitOk;
}

}  // namespace

std::atomic<bool>& InterruptFlag() { return g_interrupted; }

void InstallInterruptHandler() {
  struct sigaction sa {};
  sa.sa_handler = OnSigint;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
}

int RunCli(int argc, char** argv) {
  CLI::App app{
      "lincov: linear covariance analysis of spacecraft midcourse guidance (McLean & Cicolani "
      "1965 lunar return, FTA vs FLS).\nExit status: 0 ok, 1 numerical failure, 2 bad input, "
      "130 interrupted."};
  app.set_version_flag("--version", std::string(kVersion));
  app.require_subcommand(1);
  // One Options per subcommand: CLI11 writes an option's default into its variable when the
  // option is defined, so two subcommands sharing a variable (run's -o "report", sweep's -o
  // "sweep") would leave the last definition's default for both.
  Options ot, orun, oval, osw;
  const std::string set_help =
      "Override a config value by its YAML path, validated like the file; repeatable (e.g. "
      "errors.cutoff_sigma_mps=0.05, schedule.corrections[2].time_h=53, cases[0].k_sigma=2)";
  const std::string threads_help = "Worker threads (results do not depend on it)";

  auto* traj =
      app.add_subcommand("trajectory", "Target the reference trajectory, print its summary");
  traj->add_option("config", ot.config, "Scenario YAML file (e.g. configs/mclean1966.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  traj->add_option("--json", ot.json, "Also write the reference summary as JSON to FILE");
  traj->add_option("--oem", ot.oem, "Also write the reference as a CCSDS OEM 2.0 (KVN) file");
  traj->add_option("--oem-step", ot.oem_step_s, "OEM state spacing, s (1 to 86400)")
      ->default_val(600.0)
      ->check(CLI::Range(1.0, 86400.0));
  traj->add_option("--set", ot.set, set_help);

  auto* run = app.add_subcommand(
      "run", "Run every case with FTA and FLS guidance and write the report directory");
  run->add_option("config", orun.config, "Scenario YAML file (e.g. configs/mclean1966.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("-o,--output", orun.out_dir,
                  "Report directory (tables, figures, index.html); replaced atomically")
      ->default_val("report");
  run->add_option("--format", orun.formats,
                  "Table files to write, comma list of md, csv, tex, json (figures and "
                  "index.html are always written)")
      ->default_val(kAllFormats);
  run->add_option("--seed", orun.seed,
                  "Seed of the entry-phase Monte Carlo (overrides entry.seed; default: the "
                  "config's, 1965 in the shipped one)");
  run->add_option("--threads", orun.threads, threads_help + ", 1 to 256")
      ->default_val(1)
      ->check(CLI::Range(1, 256));
  run->add_option("--set", orun.set, set_help);
  run->add_option("--json", orun.json, "Also write results.json to FILE");
  run->add_option("--compare", orun.compare,
                  "Second scenario to compare with (e.g. configs/mclean1966_revised.yaml): adds "
                  "the schedule comparison table; --set and --seed apply to both")
      ->check(CLI::ExistingFile);

  run->add_option("--oem", orun.oem,
                  "Also write the reference with the W and P covariances after each correction "
                  "of one case and law as a CCSDS OEM 2.0 (KVN) file (km^2, km^2/s, km^2/s^2)");
  run->add_option("--oem-case", orun.oem_case, "Case of the --oem covariances")->default_val("1b");
  run->add_option("--oem-law", orun.oem_law, "Guidance law of the --oem covariances: fta or fls")
      ->default_val("fls")
      ->check(CLI::IsMember({"fta", "fls"}));
  run->add_option("--oem-step", orun.oem_step_s, "OEM state spacing, s (1 to 86400)")
      ->default_val(600.0)
      ->check(CLI::Range(1.0, 86400.0));

  auto* validate = app.add_subcommand(
      "validate",
      "Monte Carlo of the whole nonlinear flight (true trajectory, onboard filter, App. B "
      "correction errors, entry) against the linear results of one case");
  validate->add_option("config", oval.config, "Scenario YAML file (e.g. configs/mclean1966.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  validate->add_option("--case", oval.case_id, "Case id")->default_val("1b");
  validate->add_option("--samples", oval.samples, "Number of sampled flights, 2 to 1000000")
      ->default_val(2000)
      ->check(CLI::Range(2, 1000000));
  validate->add_option("--seed", oval.seed, "Seed of the per-sample random streams (default 1)");
  validate->add_option("--threads", oval.threads, threads_help + ", 1 to 256")
      ->default_val(1)
      ->check(CLI::Range(1, 256));
  validate->add_option("--json", oval.json, "Also write the comparison as JSON to FILE");
  validate->add_option("--set", oval.set, set_help);

  auto* sweep = app.add_subcommand(
      "sweep",
      "Run the scenario over a grid of config values (trade study) and write a table "
      "and figures");
  sweep->add_option("config", osw.config, "Scenario YAML file (e.g. configs/mclean1966.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  sweep
      ->add_option("--vary", osw.vary,
                   "KEY=V1,V2,... or KEY=START:STOP:STEP (STOP included), KEY a YAML path as "
                   "for --set; repeatable: the grid is the cartesian product, the first --vary "
                   "slowest")
      ->required();
  sweep->add_option("-o,--output", osw.out_dir, "Sweep directory (replaced atomically)")
      ->default_val("sweep");
  sweep->add_option("--format", osw.formats, "Table files, comma list of md, csv, tex, json")
      ->default_val(kAllFormats);
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  sweep
      ->add_option("--threads", osw.threads,
                   fmt::format("{}, 1 to 256 (default: the number of CPUs)", threads_help))
      ->default_val(hw)
      ->check(CLI::Range(1, 256));
  sweep->add_option("--case", osw.case_id,
                    "Case shown in detail (total and final correction, perigee-altitude error); "
                    "default 1b, or the first case if there is no 1b");
  sweep->add_option("--seed", osw.seed,
                    "Seed of the entry-phase Monte Carlo (overrides entry.seed)");
  sweep->add_option("--set", osw.set, set_help + "; applied before the --vary values");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::string what = e.what();
    for (char& ch : what) ch = ch == '\n' ? ' ' : ch;
    std::fprintf(stderr, "lincov: %s (see lincov --help)\n", what.c_str());
    return kExitBadInput;
  }

  try {
    if (traj->parsed()) return DoTrajectory(ot);
    if (run->parsed()) return DoRun(orun);
    if (validate->parsed()) return DoValidate(oval);
    return DoSweep(osw);
  } catch (const Interrupted&) {
    std::fputs("lincov: interrupted; no report written\n", stderr);
    return kExitInterrupted;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "lincov: %s\n", e.what());
    return kExitBadInput;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "lincov: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    const Options& o = traj->parsed() ? ot : run->parsed() ? orun : validate->parsed() ? oval : osw;
    std::fprintf(stderr, "lincov: %s: %s\n", o.config.c_str(), e.what());
    return kExitBadInput;
  } catch (const reports::GnuplotError& e) {
    if (g_interrupted.load()) {
      std::fputs("lincov: interrupted; no report written\n", stderr);
      return kExitInterrupted;
    }
    std::fprintf(stderr, "lincov: drawing a figure failed: %s\n", e.what());
    return kExitNumerical;
  } catch (const fs::filesystem_error& e) {
    std::fprintf(stderr, "lincov: writing failed: %s\n", e.what());
    return kExitNumerical;
  } catch (const std::exception& e) {
    if (g_interrupted.load()) {
      std::fputs("lincov: interrupted; no report written\n", stderr);
      return kExitInterrupted;
    }
    std::fprintf(stderr, "lincov: numerical failure: %s\n", e.what());
    return kExitNumerical;
  }
}

}  // namespace lincov
