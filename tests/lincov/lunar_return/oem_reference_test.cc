// reference: {oem: FILE} (issue 19): the shipped reference written to OEM and imported gives the
// targeted run's tables; a coarser file's difference is measured and bounded; the bad-OEM corpus
// tests/data/bad_oem/ is refused line by line.
#include "lincov/lunar_return/oem_reference.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lincov/config/config_error.h"
#include "lincov/lunar_return/config_loader.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/lunar_return/oem_export.h"
#include "models/constants.h"
#include "models/reference_frames.h"
#include "reports/oem.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
using testing::ShippedScenario;

const char* const kCorpusDir = "tests/data/bad_oem";

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The shipped config with reference: {oem: FILE, landing_latitude_deg: 13.3} (same cases,
// schedule and errors), loaded as if it lay next to FILE. `extra` adds reference keys.
ScenarioConfig ImportConfig(const std::string& oem_path, const std::string& extra = "",
                            const std::string& config = "configs/mclean1966.yaml") {
  YAML::Node root = YAML::LoadFile(config);
  YAML::Node ref;
  ref["oem"] = std::filesystem::path(oem_path).filename().string();
  ref["landing_latitude_deg"] = root["reference"]["landing_latitude_deg"];
  ref["entry_range_angle_guess_rad"] = root["reference"]["entry_range_angle_guess_rad"];
  if (!extra.empty()) {
    const YAML::Node more = YAML::Load(extra);
    for (const auto& kv : more) ref[kv.first.as<std::string>()] = kv.second;
  }
  root["reference"] = ref;
  YAML::Emitter out;
  out << root;
  const std::string config_path =
      (std::filesystem::path(oem_path).parent_path() / "import.yaml").string();
  return LoadScenarioConfigFromString(out.c_str(), config_path);
}

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("lincov_oem_reference_" + name);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// The largest relative difference of Table II (per-correction RMS and total, both laws, every
// case) between two runs.
double TableIIRelativeDifference(const LunarReturnResults& a, const LunarReturnResults& b) {
  double worst = 0.0;
  auto rel = [&](double x, double y) {
    worst = std::max(worst, std::abs(x - y) / std::max(std::abs(y), 1e-300));
  };
  for (std::size_t i = 0; i < a.cases.size(); ++i) {
    const LawResult* la[2] = {&a.cases[i].fta, &a.cases[i].fls};
    const LawResult* lb[2] = {&b.cases[i].fta, &b.cases[i].fls};
    for (int l = 0; l < 2; ++l) {
      EXPECT_EQ(la[l]->corrections_rms_mps.size(), lb[l]->corrections_rms_mps.size());
      for (std::size_t n = 0; n < la[l]->corrections_rms_mps.size(); ++n) {
        rel(la[l]->corrections_rms_mps[n], lb[l]->corrections_rms_mps[n]);
      }
      rel(la[l]->total_rms_mps, lb[l]->total_rms_mps);
    }
  }
  return worst;
}

// Tables IV-VII, both laws, every case: the largest relative difference of the Monte Carlo RMS
// values (the tables' entries; `linear` false) or of their linearized companions (J W J^T with
// the finite-difference entry Jacobian of entry_phase.h; `linear` true).
double EntryTablesRelativeDifference(const LunarReturnResults& a, const LunarReturnResults& b,
                                     bool linear) {
  double worst = 0.0;
  auto rel = [&](double x, double y) {
    worst = std::max(worst, std::abs(x - y) / std::max(std::abs(y), 1e-300));
  };
  for (std::size_t i = 0; i < a.cases.size(); ++i) {
    const EntryTables* ta[2] = {&a.cases[i].fta.entry, &a.cases[i].fls.entry};
    const EntryTables* tb[2] = {&b.cases[i].fta.entry, &b.cases[i].fls.entry};
    for (int l = 0; l < 2; ++l) {
      const EntryTables& x = *ta[l];
      const EntryTables& y = *tb[l];
      if (linear) {
        rel(x.perigee_altitude_rms_km_linear, y.perigee_altitude_rms_km_linear);
        rel(x.crossrange_rms_km_linear, y.crossrange_rms_km_linear);
        rel(x.entry_range_total_rms_km_linear, y.entry_range_total_rms_km_linear);
        rel(x.landing_time_total_rms_s_linear, y.landing_time_total_rms_s_linear);
      } else {
        rel(x.perigee_altitude_rms_km, y.perigee_altitude_rms_km);
        rel(x.crossrange_rms_km, y.crossrange_rms_km);
        rel(x.entry_range_deviation_rms_km, y.entry_range_deviation_rms_km);
        rel(x.entry_range_total_rms_km, y.entry_range_total_rms_km);
        rel(x.landing_time_deviation_rms_s, y.landing_time_deviation_rms_s);
        rel(x.landing_time_total_rms_s, y.landing_time_total_rms_s);
      }
    }
  }
  return worst;
}

// Bounds of the coarse import (measured values in the test's comment).
// Measured (600 s grid, LAGRANGE 8) on the Apollo-11-site geometry, which the test uses: entry
// state off by 23.2 km (entry time +18.5 s), Table II within 5.45e-3 relative of the targeted
// run. Bounds about 3x the measurement: a file twice as coarse or a lower degree exceeds them, a
// correct import of this file cannot. (The default geometry, 25 deg N at phi 0.995, has the same
// 23.2 km entry error but 7.8e-2 in Table II: there the site solved on the imported entry track
// moves its FLS corrections, the smallest of which are 0.46 m/s, by more.)
constexpr double kCoarseTableIIBound = 1.5e-2;
constexpr double kCoarseDriftBoundKm = 70.0;
// The coarse file is interpolated at entry (not read at a sample): its difference is far above
// the fine file's 1e-7.
constexpr double kCoarseTableIIAtLeast = 1e-4;

const LunarReturnResults& TargetedResults() {
  static const LunarReturnResults r = RunLunarReturn(ShippedScenario(), 2);
  return r;
}

// Our export of the shipped reference (60 s grid, every event and entry a state, LAGRANGE 8)
// imported: every node of the STM table is a state of the file, so the import's STMs start from
// our own states rounded to 16 digits (oem.h: <= 5e-16 relative, 2e-10 km) and microsecond
// epochs (<= 0.5 us x ~1 km/s = 5e-7 km). The targeted run's tables must come back within 1e-6
// relative: the seed tables' own resolution is 3-4 digits, and a one-line bug in the import (a
// site off the track, the perigee radius of the spec not the file's, a frame-bias sign) moves
// them by 1e-4 or more. The drift of our dynamics from the file is what the rounding gives.
TEST(OemReference, ExportedReferenceImportsToTheSameTables) {
  const LunarReturnScenario& targeted = ShippedScenario();
  const std::string dir = TempDir("fine");
  const std::string path = dir + "/ref.oem";
  OemOptions opt;
  opt.step_s = 60.0;
  opt.creation_date = "2026-01-01T00:00:00";
  std::ofstream(path) << reports::WriteOemKvn(ReferenceOem(targeted, opt));
  const LunarReturnScenario imported = BuildLunarReturn(ImportConfig(path));
  ASSERT_TRUE(imported.oem_drift.has_value());
  std::printf("fine import: drift at entry %.6e km, max %.6e km, velocity %.3e km/s\n",
              imported.oem_drift->at_entry_km, imported.oem_drift->max_km,
              imported.oem_drift->velocity_at_entry_kms);
  // Drift ~ 0: measured ~1e-6 km (rounding of 16 digits and microsecond epochs through the
  // flight); 1e-3 km (1 m) is 1000 times that and 1e4 times below the default 10 km bound.
  EXPECT_LT(imported.oem_drift->at_entry_km, 1e-3);
  // Entry time: the import finds the 6500 km crossing on the Lagrange interpolant of the 60 s
  // states (microsecond epoch text, <= 0.5 us each); the targeted entry epoch is off the true
  // crossing by the targeting's entry-timing residual (|r0| / |v|, within its convergence
  // criterion up to 1.3e-4 s; 1.5 us here). Measured difference 5.4 us (2 us with the previous
  // targeting's residual); 1e-5 s (0.1 km of flight path, 1e5 times below the 1 s of issue 19's
  // acceptance) bounds it: a wrong crossing (another root, a linear interpolation over 60 s) is
  // off by 1e-3 s or more.
  EXPECT_NEAR(imported.reference.entry_time, targeted.reference.entry_time, 1e-5);
  EXPECT_NEAR(imported.reference.perigee_time, targeted.reference.perigee_time, 1e-3);
  EXPECT_NEAR(imported.reference.entry_range_angle, targeted.reference.entry_range_angle, 1e-7);
  EXPECT_NEAR(imported.reference.azimuth, targeted.reference.azimuth, 1e-7);
  EXPECT_NEAR(imported.reference.landing_time, targeted.reference.landing_time, 1e-3);
  EXPECT_NEAR(imported.reference.site.east_longitude_rad,
              targeted.reference.site.east_longitude_rad, 1e-6);
  const LunarReturnResults results = RunLunarReturn(imported, 2);
  const double table2 = TableIIRelativeDifference(results, TargetedResults());
  const double entry = EntryTablesRelativeDifference(results, TargetedResults(), false);
  const double entry_linear = EntryTablesRelativeDifference(results, TargetedResults(), true);
  std::printf(
      "fine import: Table II max rel diff %.3e, Tables IV-VII (Monte Carlo) %.3e, their "
      "linearized columns %.3e\n",
      table2, entry, entry_linear);
  EXPECT_LT(table2, 1e-6);
  EXPECT_LT(entry, 1e-6);
  // The linearized columns come from a central-difference Jacobian good to ~1e-5 relative
  // (entry_phase.h: the ulp of the absolute entry time turns the site by 8.6e-12 rad): any change
  // of the reference at round-off level moves them by up to that; they are compared at it.
  EXPECT_LT(entry_linear, 1e-5);
}

// The same reference on a 600 s grid only (no event or entry states: entry is found on the
// interpolant, the events are grid points) and its last state (vacuum perigee, the first past
// entry), LAGRANGE 8. The difference is the interpolation
// error at entry (the last 600 s before entry span ~6000 km at ~10 km/s) carried into the
// arrival parameters; measured below and bounded with a margin of ~3.
TEST(OemReference, CoarseGridImportMeasuredDifference) {
  const LunarReturnScenario& targeted = testing::Apollo11SiteScenario();
  OemOptions opt;
  opt.step_s = 600.0;
  opt.creation_date = "2026-01-01T00:00:00";
  reports::Oem oem = ReferenceOem(targeted, opt);
  reports::OemSegment& seg = oem.segments.front();
  std::vector<reports::OemEpochState> grid;
  for (std::size_t k = 0; k < seg.states.size(); ++k) {
    const double t = *models::CcsdsEpochToTdbSeconds(seg.states[k].epoch, "TDB");
    const double steps = (t - targeted.t_tei()) / opt.step_s;
    if (std::abs(steps - std::round(steps)) < 1e-6 || k + 1 == seg.states.size()) {
      grid.push_back(seg.states[k]);
    }
  }
  seg.states = grid;
  seg.stop_time = grid.back().epoch;
  const std::string dir = TempDir("coarse");
  const std::string path = dir + "/ref600.oem";
  std::ofstream(path) << reports::WriteOemKvn(oem);
  // The default 10 km bound refuses this file (its entry state is off by the interpolation
  // error, which the drift measures); 100 km lets the difference be measured.
  const LunarReturnScenario imported = BuildLunarReturn(
      ImportConfig(path, "{oem_max_drift_km: 100}", "configs/mclean1966_apollo11_site.yaml"));
  const LunarReturnResults results = RunLunarReturn(imported, 2);
  const double table2 = TableIIRelativeDifference(results, RunLunarReturn(targeted, 2));
  std::printf(
      "coarse import (%zu states): drift at entry %.6e km, max %.6e km; entry time "
      "%+.6e s; Table II max rel diff %.3e\n",
      grid.size(), imported.oem_drift->at_entry_km, imported.oem_drift->max_km,
      imported.reference.entry_time - targeted.reference.entry_time, table2);
  EXPECT_LT(table2, kCoarseTableIIBound);
  EXPECT_GT(table2, kCoarseTableIIAtLeast);
  EXPECT_LT(imported.oem_drift->at_entry_km, kCoarseDriftBoundKm);
}

// The corpus: every file listed in expected.txt is refused with its fragment, and every .oem
// file of the folder but valid_base.oem is listed (a new file without an expectation fails).
TEST(OemReference, BadOemCorpusIsRefusedLineByLine) {
  std::ifstream in(std::string(kCorpusDir) + "/expected.txt");
  ASSERT_TRUE(in.good());
  std::vector<std::string> listed;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t tab = line.find('\t');
    ASSERT_NE(tab, std::string::npos) << line;
    const std::string file = line.substr(0, tab);
    const std::string fragment = line.substr(tab + 1);
    listed.push_back(file);
    std::string message;
    try {
      (void)ParseOemReference(ReadText(std::string(kCorpusDir) + "/" + file), file,
                              c::kEntryRadius);
    } catch (const ConfigError& e) {
      message = e.what();
    }
    EXPECT_NE(message.find(fragment), std::string::npos)
        << file << "\n  message:  " << message << "\n  expected: " << fragment;
  }
  EXPECT_GE(listed.size(), 15u);
  for (const auto& entry : std::filesystem::directory_iterator(kCorpusDir)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".oem" || name == "valid_base.oem") continue;
    EXPECT_NE(std::find(listed.begin(), listed.end(), name), listed.end())
        << name << " has no line in expected.txt";
  }
  // The base itself is accepted: each refusal above is its file's one change.
  const OemReference base = ParseOemReference(ReadText(std::string(kCorpusDir) + "/valid_base.oem"),
                                              "valid_base.oem", c::kEntryRadius);
  EXPECT_EQ(base.times.size(), 22u);
}

// A drift above reference.oem_max_drift_km is refused with the measured drift (exit 2): the
// fine file with the bound set below its drift.
TEST(OemReference, DriftAboveTheBoundIsRefused) {
  const std::string dir = TempDir("drift");
  const std::string path = dir + "/ref.oem";
  OemOptions opt;
  opt.step_s = 600.0;
  opt.creation_date = "2026-01-01T00:00:00";
  std::ofstream(path) << reports::WriteOemKvn(ReferenceOem(ShippedScenario(), opt));
  try {
    (void)BuildLunarReturn(ImportConfig(path, "{oem_max_drift_km: 1.0e-12}"));
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("reference.oem: expected our dynamics from the imported TEI state within "
                     "reference.oem_max_drift_km = 1e-12 km"),
              std::string::npos)
        << m;
  }
}

}  // namespace
}  // namespace lincov
