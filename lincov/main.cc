// The `lincov` command line. Exit status: 0 ok, 2 bad input (config, --set, arguments),
// 1 numerical failure; one clear line on stderr.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lincov/config_loader.h"
#include "lincov/lunar_return.h"
#include "lincov/lunar_return_run.h"
#include "lincov/oem_export.h"
#include "lincov/psd_check.h"
#include "lincov/results_json.h"
#include "models/constants.h"
#include "models/time_scales.h"
#include "reports/atomic_file.h"
#include "reports/oem.h"

namespace {

namespace c = lincov::constants;
constexpr int kExitOk = 0;
constexpr int kExitNumerical = 1;
constexpr int kExitBadInput = 2;

void PrintTrajectory(const lincov::LunarReturnScenario& s) {
  const auto& r = s.reference;
  fmt::print("Reference trajectory: {}\n", s.config.name);
  fmt::print("  TEI              {} UTC  (TDB JD {:.6f})\n",
             lincov::models::TdbSecondsToIso(r.tei_time),
             c::kJ2000Jd + r.tei_time / c::kSecondsPerDay);
  fmt::print(
      "  parking orbit    {:.3f} km altitude, TEI speed {:.6f} km/s rel. Moon, angle {:.6f} rad\n",
      r.pericynthion_altitude_km, r.tei_speed_mci, r.tei_position_angle);
  fmt::print("  entry (6500 km)  {} UTC, {:.4f} h after TEI, speed {:.5f} km/s\n",
             lincov::models::TdbSecondsToIso(r.entry_time), (r.entry_time - r.tei_time) / 3600.0,
             r.entry_state.tail<3>().norm());
  fmt::print("  vacuum perigee   {:.4f} km altitude, {:.4f} h after TEI, V_p {:.5f} km/s\n",
             r.perigee_radius_km - c::kRadiusEarth, (r.perigee_time - r.tei_time) / 3600.0,
             r.perigee_speed);
  fmt::print("  landing          {} UTC at {:.4f} deg N {:.4f} deg E (D_L {:.4f} deg)\n",
             lincov::models::TdbSecondsToIso(r.landing_time),
             s.spec.site.geodetic_latitude_rad * c::kRadToDeg,
             s.spec.site.east_longitude_rad * c::kRadToDeg, r.landing_declination * c::kRadToDeg);
  fmt::print("  arrival params   phi {:.6f} rad, alpha {:.4f} deg, t_F {:.2f} s\n",
             r.entry_range_angle, r.azimuth * c::kRadToDeg, r.landing_time - r.entry_time);
  fmt::print("  Ceres            {}\n", r.ceres_report);
  fmt::print("  residuals (km)   {:.2e} {:.2e} {:.2e} {:.2e}\n", r.final_residual_km[0],
             r.final_residual_km[1], r.final_residual_km[2], r.final_residual_km[3]);
}

void PrintResults(const lincov::LunarReturnResults& res) {
  fmt::print("\nRMS velocity corrections, m/s (seed 001 Table II layout)\n");
  fmt::print(
      "{:<5} {:>6} {:>5} {:>9} | {:>7} {:>7} {:>7} {:>7} | {:>7} {:>7} {:>7} {:>7} | {:>5}\n",
      "case", "k", "mech", "injection", "FTA 1", "2", "3", "total", "FLS 1", "2", "3", "total",
      "ratio");
  for (const auto& cr : res.cases) {
    fmt::print("{:<5} {:>6g} {:>5} {:>9} |", cr.config.id, cr.config.k_sigma,
               cr.config.mechanization_errors ? "std" : "none",
               cr.config.injection == lincov::InjectionKind::kStandard ? "standard" : "spherical");
    for (double v : cr.fta.corrections_rms_mps) fmt::print(" {:>7.3f}", v);
    fmt::print(" {:>7.3f} |", cr.fta.total_rms_mps);
    for (double v : cr.fls.corrections_rms_mps) fmt::print(" {:>7.3f}", v);
    fmt::print(" {:>7.3f} | {:>5.3f}\n", cr.fls.total_rms_mps, cr.fls_to_fta_total_ratio);
  }
  fmt::print("\nFLS adjustments (C13): entry range km, landing time s\n");
  for (const auto& cr : res.cases) {
    fmt::print("{:<5} {:>9.2f} {:>9.2f}   from (C4) W: {:>9.2f} {:>9.2f}\n", cr.config.id,
               cr.fls.entry_range_adjustment_rms_km.value_or(0),
               cr.fls.landing_time_adjustment_rms_s.value_or(0),
               cr.fls.entry_range_adjustment_from_w_rms_km.value_or(0),
               cr.fls.landing_time_adjustment_from_w_rms_s.value_or(0));
  }
}

void WriteText(const std::string& path, const std::string& text) {
  const std::filesystem::path p(path);
  lincov::reports::WriteFileAtomically(p, text);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lincov: linear covariance analysis of spacecraft midcourse guidance"};
  app.set_version_flag("--version", std::string("lincov 0.1.0"));
  app.require_subcommand(1);

  std::string config_path;
  std::vector<std::string> overrides;
  std::string json_path;

  auto* traj =
      app.add_subcommand("trajectory", "Target the reference trajectory and print its summary");
  traj->add_option("config", config_path, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  traj->add_option("--json", json_path, "Write the reference summary as JSON to FILE");
  std::string oem_path;
  double oem_step_s = 600.0;
  traj->add_option("--oem", oem_path, "Write the reference as a CCSDS OEM 2.0 (KVN) file");
  traj->add_option("--oem-step", oem_step_s, "OEM state spacing, s")
      ->default_val(600.0)
      ->check(CLI::Range(1.0, 86400.0));
  traj->add_option(
      "--set", overrides,
      "Override a config value: KEY=VALUE (YAML path, e.g. reference.tei_to_entry_h=58)");

  int threads = 1;
  auto* run = app.add_subcommand("run", "Run every case with FTA and FLS guidance");
  run->add_option("config", config_path, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("--json", json_path, "Write the results as JSON to FILE");
  run->add_option("--threads", threads, "Worker threads (results do not depend on it)")
      ->default_val(1)
      ->check(CLI::Range(1, 256));
  run->add_option(
      "--set", overrides,
      "Override a config value: KEY=VALUE (YAML path, e.g. errors.cutoff_sigma_mps=0.05)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  try {
    const lincov::ScenarioConfig config = lincov::LoadScenarioConfig(config_path, overrides);
    const lincov::LunarReturnScenario scenario = lincov::BuildLunarReturn(config);
    if (traj->parsed()) {
      PrintTrajectory(scenario);
      if (!json_path.empty()) {
        WriteText(json_path, lincov::DumpJson(lincov::TrajectoryJson(scenario)));
      }
      if (!oem_path.empty()) {
        lincov::OemOptions opt;
        opt.step_s = oem_step_s;
        WriteText(oem_path, lincov::reports::WriteOemKvn(lincov::ReferenceOem(scenario, opt)));
      }
      return kExitOk;
    }
    const lincov::LunarReturnResults results = lincov::RunLunarReturn(scenario, threads);
    PrintTrajectory(scenario);
    PrintResults(results);
    if (!json_path.empty()) {
      WriteText(json_path, lincov::DumpJson(lincov::ResultsJson(scenario, results)));
    }
    return kExitOk;
  } catch (const lincov::ConfigError& e) {
    std::fprintf(stderr, "lincov: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "lincov: %s: %s\n", config_path.c_str(), e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lincov: numerical failure: %s\n", e.what());
    return kExitNumerical;
  }
}
