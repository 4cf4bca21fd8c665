// The lunar-return report's tables (declared in lunar_return_report.h): Tables II-VII of seed
// 001, the seed comparison, the schedule comparison, conditioning, seed vs fit vs default, and the
// augmented state's tables in their place. Figures, the page and the directory are in
// lunar_return_report.cc.
#include "lincov/lunar_return/lunar_return_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <map>
#include <sstream>
#include <utility>

#include "lincov/lunar_return/augmented_report.h"
#include "lincov/lunar_return/conditioning.h"
#include "lincov/lunar_return/report_common.h"
#include "lincov/lunar_return/results_json.h"
#include "lincov/sampling/parallel_for.h"
#include "models/constants.h"
#include "models/time_scales.h"
#include "reports/atomic_file.h"

namespace lincov {
namespace c = lincov::constants;
using reports::Cell;
using reports::Column;
using reports::Table;

namespace {

using report_common::FindCase;
using report_common::kFls;
using report_common::kFta;
using report_common::MaxCorrections;

// --- The seed's printed values (001, Tables II-VII; case ids as printed, "la" read as "1a") ---

/// 001 Table II: FTA corrections 1, 2, 3, total; FLS the same; ratio of totals FLS / FTA, m/s.
struct SeedTableIIRow {
  const char* id;
  double fta[4];
  double fls[4];
  double ratio;
};
constexpr SeedTableIIRow kSeedTableII[] = {
    {"1a", {1.37, 1.08, 0.72, 3.17}, {0.94, 0.55, 0.14, 1.63}, 0.52},
    {"2a", {4.58, 1.32, 0.75, 6.65}, {3.15, 0.66, 0.15, 3.96}, 0.59},
    {"3a", {14.61, 1.64, 0.84, 17.09}, {10.04, 0.77, 0.15, 10.96}, 0.64},
    {"1b", {1.37, 1.11, 0.83, 3.31}, {0.94, 0.58, 0.26, 1.78}, 0.54},
    {"2b", {4.58, 1.36, 0.86, 6.80}, {3.15, 0.69, 0.27, 4.11}, 0.60},
    {"3b", {14.61, 1.76, 0.94, 17.31}, {10.04, 0.83, 0.27, 11.14}, 0.64},
    {"1c", {2.79, 1.47, 0.93, 5.19}, {2.68, 0.71, 0.27, 3.66}, 0.70},
    {"3c", {28.62, 2.47, 0.99, 32.08}, {27.22, 1.15, 0.27, 28.64}, 0.89},
};

/// 001 Table III: second and third corrections due to errors in the previous one, m/s.
struct SeedTableIIIRow {
  const char* id;
  double fta[2];
  double fls[2];
};
constexpr SeedTableIIIRow kSeedTableIII[] = {
    {"1b", {0.24, 0.40}, {0.16, 0.20}},
    {"2b", {0.31, 0.40}, {0.18, 0.20}},
    {"3b", {0.63, 0.41}, {0.30, 0.20}},
};

/// 001 Tables IV (perigee altitude, km) and V (crossrange, km): FTA, FLS.
struct SeedPairRow {
  const char* id;
  double fta;
  double fls;
};
constexpr SeedPairRow kSeedTableIV[] = {{"1a", 1.45, 1.44}, {"2a", 1.51, 1.49}, {"3a", 1.54, 1.51},
                                        {"1b", 1.50, 2.11}, {"2b", 1.56, 2.17}, {"3b", 1.58, 2.20}};
constexpr SeedPairRow kSeedTableV[] = {{"1a", 3.82, 0.59}, {"2a", 5.61, 0.61}, {"3a", 12.26, 0.62},
                                       {"1b", 3.85, 0.92}, {"2b", 5.67, 0.93}, {"3b", 12.37, 0.93}};
/// 001 Table VI (km) and VII (s): FTA total; FLS deviation, adjustment, total.
struct SeedEntryRow {
  const char* id;
  double fta_total;
  double fls_deviation;
  double fls_adjustment;
  double fls_total;
};
constexpr SeedEntryRow kSeedTableVI[] = {
    {"1a", 12.8, 12.8, 23.2, 26.5},   {"2a", 13.3, 13.1, 72.2, 73.3},
    {"3a", 13.7, 13.3, 227.8, 227.8}, {"1b", 13.3, 19.1, 23.2, 30.0},
    {"2b", 13.9, 19.6, 72.2, 74.8},   {"3b", 14.3, 19.8, 227.8, 227.8}};
constexpr SeedEntryRow kSeedTableVII[] = {
    {"1a", 3.74, 3.72, 69, 70}, {"2a", 3.80, 3.79, 215, 215}, {"3a", 3.96, 3.94, 680, 680},
    {"1b", 3.83, 3.73, 69, 70}, {"2b", 3.87, 3.82, 215, 215}, {"3b", 4.02, 3.96, 680, 680}};

/// 001, Results, "Effect of changing observation and velocity correction schedule", case 1b FLS:
/// standard -> revised schedule.
constexpr double kSeedRevisedPerigeeStandardKm = 2.11;
constexpr double kSeedRevisedPerigeeRevisedKm = 1.57;
constexpr double kSeedRevisedFinalStandardMps = 0.26;
constexpr double kSeedRevisedFinalRevisedMps = 0.53;

template <typename Row, std::size_t N>
const Row* FindSeedRow(const Row (&rows)[N], const std::string& id) {
  for (const Row& r : rows) {
    if (id == r.id) return &r;
  }
  return nullptr;
}

Cell Num(double v) { return Cell{v}; }
Cell Missing() { return Cell{}; }
Cell Opt(const std::optional<double>& v) { return v ? Cell{*v} : Cell{}; }

std::string Ordinal(std::size_t n) {
  switch (n) {
    case 1:
      return "1st";
    case 2:
      return "2nd";
    case 3:
      return "3rd";
    default:
      return fmt::format("{}th", n);
  }
}

std::string Interval(const std::pair<double, double>& ci, int decimals) {
  return fmt::format("{} – {}", reports::FormatNumber(ci.first, decimals),
                     reports::FormatNumber(ci.second, decimals));
}

std::string MechanizationText(const CaseConfig& cs) {
  return cs.mechanization_errors ? "Standard" : "None";
}
std::string InjectionText(const CaseConfig& cs) {
  return cs.injection == InjectionKind::kStandard ? "Standard" : "Spherical";
}

/// A note on the entry-phase Monte Carlo of every case and law (sample counts and failures).
std::string EntrySamplesNote(const LunarReturnResults& r) {
  int samples = 0, failed = 0;
  std::string first;
  for (const CaseResult& cr : r.cases) {
    for (const LawResult* law : {&cr.fta, &cr.fls}) {
      samples = std::max(samples, law->entry.entry_samples);
      failed += law->entry.entry_samples_failed;
      if (first.empty() && law->entry.entry_samples_failed > 0) {
        first = fmt::format(" (first: case {} {}: {})", cr.config.id, law->law,
                            law->entry.entry_first_failure);
      }
    }
  }
  return fmt::format(
      "Entry-phase Monte Carlo (001 App. D) from W just after the final correction: {} samples per "
      "case and law; {} samples in all did not reach entry and are not in the statistics{}.",
      samples, failed, first);
}

}  // namespace

// --- Tables ---

Table TableII(const LunarReturnResults& r) {
  const std::size_t n = MaxCorrections(r);
  Table t;
  t.id = "table2";
  t.number = "II";
  t.title = "RMS velocity corrections";
  t.stub_header = "Case";
  t.columns = {{"kσ", "", 0}, {"Velocity correction errors", "", 0}, {"Injection errors", "", 0}};
  for (const char* group : {kFta, kFls}) {
    for (std::size_t k = 1; k <= n; ++k) t.columns.push_back({std::to_string(k), "m/s", 2, group});
    t.columns.push_back({"Total", "m/s", 2, group});
  }
  t.columns.push_back({"Ratio of totals, FLS / FTA", "", 2});
  for (const CaseResult& cr : r.cases) {
    std::vector<Cell> cells = {Num(cr.config.k_sigma), MechanizationText(cr.config),
                               InjectionText(cr.config)};
    for (const LawResult* law : {&cr.fta, &cr.fls}) {
      for (std::size_t k = 0; k < n; ++k) {
        cells.push_back(k < law->corrections_rms_mps.size() ? Num(law->corrections_rms_mps[k])
                                                            : Missing());
      }
      cells.push_back(Num(law->total_rms_mps));
    }
    cells.push_back(Num(cr.fls_to_fta_total_ratio));
    t.AddRow(cr.config.id, std::move(cells));
  }
  t.notes.push_back(
      "Correction n, m/s: sqrt(tr C_n), C_n = G_n (W - P) G_n^T + S_n (001 (C14)); Total is the "
      "sum of the RMS values, as the seed adds them. kσ multiplies the injection covariance.");
  return t;
}

Table TableIISeedComparison(const LunarReturnResults& r) {
  const std::size_t n = MaxCorrections(r);
  Table t;
  t.id = "table2_seed";
  t.title = "Seed vs lincov: RMS velocity corrections (001 Table II)";
  t.stub_header = "Case, law";
  for (std::size_t k = 1; k <= n + 1; ++k) {
    const std::string group = k <= n ? fmt::format("Correction {}", k) : "Total";
    t.columns.push_back({"seed", "m/s", 2, group});
    t.columns.push_back({"lincov", "m/s", 2, group});
  }
  t.columns.push_back({"seed", "", 2, "Ratio FLS / FTA"});
  t.columns.push_back({"lincov", "", 2, "Ratio FLS / FTA"});
  for (const CaseResult& cr : r.cases) {
    const SeedTableIIRow* seed = FindSeedRow(kSeedTableII, cr.config.id);
    for (const LawResult* law : {&cr.fta, &cr.fls}) {
      const bool fls = law == &cr.fls;
      const double* seed_values = seed == nullptr ? nullptr : (fls ? seed->fls : seed->fta);
      std::vector<Cell> cells;
      for (std::size_t k = 0; k <= n; ++k) {
        const bool total = k == n;
        // The seed has corrections 1-3 and the total (its column 3).
        cells.push_back(seed_values != nullptr && (total || k < 3) ? Num(seed_values[total ? 3 : k])
                                                                   : Missing());
        if (total) {
          cells.push_back(Num(law->total_rms_mps));
        } else {
          cells.push_back(k < law->corrections_rms_mps.size() ? Num(law->corrections_rms_mps[k])
                                                              : Missing());
        }
      }
      cells.push_back(fls && seed != nullptr ? Num(seed->ratio) : Missing());
      cells.push_back(fls ? Num(cr.fls_to_fta_total_ratio) : Missing());
      t.AddRow(cr.config.id + (fls ? " FLS" : " FTA"), std::move(cells));
    }
  }
  t.notes.push_back(
      "Seed columns: 001 Table II, the cell of the same case (row), guidance law (column group "
      "'Fixed-time-of-arrival' or 'Fixed-landing-site') and correction number. Our reference, "
      "frame and Table I orientation are not the seed's (DESIGN.md, 'FLS vs FTA depends on "
      "geometry'): expect the first correction to scale like the seed's with kσ and the FLS "
      "saving to differ.");
  return t;
}

Table TableIII(const LunarReturnResults& r) {
  const std::size_t n = MaxCorrections(r);
  Table t;
  t.id = "table3";
  t.number = "III";
  t.title = "Corrections due to errors in previous correction";
  t.stub_header = "Case";
  for (const char* group : {kFta, kFls}) {
    for (std::size_t k = 2; k <= n; ++k) {
      t.columns.push_back({Ordinal(k) + ", (C16) term", "m/s", 2, group});
      t.columns.push_back({Ordinal(k) + ", exact share", "m/s", 2, group});
      if (k <= 3) t.columns.push_back({Ordinal(k) + ", seed", "m/s", 2, group});
    }
  }
  for (const CaseResult& cr : r.cases) {
    if (!cr.config.mechanization_errors) continue;
    const SeedTableIIIRow* seed = FindSeedRow(kSeedTableIII, cr.config.id);
    std::vector<Cell> cells;
    for (const LawResult* law : {&cr.fta, &cr.fls}) {
      const bool fls = law == &cr.fls;
      for (std::size_t k = 2; k <= n; ++k) {
        const std::size_t i = k - 1;
        cells.push_back(i < law->previous_correction_error_rms_mps.size()
                            ? Opt(law->previous_correction_error_rms_mps[i])
                            : Missing());
        cells.push_back(i < law->previous_correction_error_exact_rms_mps.size()
                            ? Opt(law->previous_correction_error_exact_rms_mps[i])
                            : Missing());
        if (k <= 3) {
          cells.push_back(seed != nullptr ? Num((fls ? seed->fls : seed->fta)[k - 2]) : Missing());
        }
      }
    }
    t.AddRow(cr.config.id, std::move(cells));
  }
  t.notes.push_back(
      "(C16) term: sqrt(tr G_n Φ S_{n-1} Φ^T G_n^T), the seed's measure of the part of correction "
      "n caused by the mechanization error S_{n-1} of the previous correction. Exact share: the "
      "part of C_n due to S_{n-1} by linear superposition of the error sources (the (C16) term "
      "ignores how the filter and later corrections respond to S_{n-1}). Seed: 001 Table III, "
      "same case and column. Cases without mechanization errors have none (0) and are omitted.");
  return t;
}

namespace {

/// Tables IV and V: RMS (Monte Carlo), its 95 % interval, linear, seed; FTA and FLS.
Table PairEntryTable(const LunarReturnResults& r, const std::string& id, const std::string& number,
                     const std::string& title, const SeedPairRow* seed_rows, std::size_t n_seed,
                     double EntryTables::*rms, double EntryTables::*linear,
                     std::pair<double, double> EntryTables::*ci) {
  Table t;
  t.id = id;
  t.number = number;
  t.title = title;
  t.stub_header = "Case";
  for (const char* group : {kFta, kFls}) {
    t.columns.push_back({"RMS", "km", 2, group});
    t.columns.push_back({"95 % interval", "km", 2, group});
    t.columns.push_back({"linear", "km", 2, group});
    t.columns.push_back({"seed", "km", 2, group});
  }
  for (const CaseResult& cr : r.cases) {
    const SeedPairRow* seed = nullptr;
    for (std::size_t i = 0; i < n_seed; ++i) {
      if (cr.config.id == seed_rows[i].id) seed = &seed_rows[i];
    }
    std::vector<Cell> cells;
    for (const LawResult* law : {&cr.fta, &cr.fls}) {
      cells.push_back(Num(law->entry.*rms));
      cells.push_back(Interval(law->entry.*ci, 2));
      cells.push_back(Num(law->entry.*linear));
      cells.push_back(seed != nullptr ? Num(law == &cr.fta ? seed->fta : seed->fls) : Missing());
    }
    t.AddRow(cr.config.id, std::move(cells));
  }
  t.notes.push_back(
      "RMS: Monte Carlo of the landing conditions (001 App. D) with its 95 % confidence interval; "
      "linear: sqrt(J W J^T) from the Jacobian of the same landing model. Seed: 001 Table " +
      number + ", same case and law.");
  t.notes.push_back(EntrySamplesNote(r));
  return t;
}

/// Tables VI and VII: FTA total; FLS deviation, adjustment, total; seed totals.
Table DeviationAdjustmentTable(const LunarReturnResults& r, const std::string& id,
                               const std::string& number, const std::string& title,
                               const std::string& unit, int decimals, int adjustment_decimals,
                               const SeedEntryRow* seed_rows, std::size_t n_seed,
                               double EntryTables::*deviation, double EntryTables::*total,
                               std::optional<double> LawResult::*adjustment,
                               const std::string& quantity) {
  Table t;
  t.id = id;
  t.number = number;
  t.title = title;
  t.stub_header = "Case";
  t.columns = {{"Total deviation", unit, decimals, kFta},
               {"Total deviation, seed", unit, decimals, kFta},
               {quantity + " deviation", unit, decimals, kFls},
               {quantity + " adjustment", unit, adjustment_decimals, kFls},
               {"Total deviation", unit, adjustment_decimals, kFls},
               {"Total deviation, seed", unit, adjustment_decimals, kFls}};
  for (const CaseResult& cr : r.cases) {
    const SeedEntryRow* seed = nullptr;
    for (std::size_t i = 0; i < n_seed; ++i) {
      if (cr.config.id == seed_rows[i].id) seed = &seed_rows[i];
    }
    t.AddRow(cr.config.id, {Num(cr.fta.entry.*total), seed ? Num(seed->fta_total) : Missing(),
                            Num(cr.fls.entry.*deviation), Opt(cr.fls.*adjustment),
                            Num(cr.fls.entry.*total), seed ? Num(seed->fls_total) : Missing()});
  }
  t.notes.push_back(
      "Deviation: Monte Carlo RMS (001 App. D). FLS adjustment: the RMS change of the arrival "
      "parameter the FLS law makes, from the (C13) ζ statistics summed over the corrections; "
      "total: root sum square of deviation and adjustment (001, 'Downrange'). FTA makes no "
      "adjustment, so its total is its deviation. Seed: 001 Table " +
      number + ", same case and column.");
  if (std::any_of(r.cases.begin(), r.cases.end(),
                  [](const CaseResult& cr) { return cr.fls.augmented && cr.fls.entry_c4; })) {
    t.notes.push_back(
        "With error_states: or filter: (an augmented state) the FLS total is that of the full "
        "(C4) W, deviation and accepted adjustment together: the root sum square takes them as "
        "independent, which biases and a mistuned filter break.");
  }
  t.notes.push_back(EntrySamplesNote(r));
  return t;
}

}  // namespace

Table TableIV(const LunarReturnResults& r) {
  return PairEntryTable(r, "table4", "IV", "RMS perigee altitude deviations", kSeedTableIV,
                        std::size(kSeedTableIV), &EntryTables::perigee_altitude_rms_km,
                        &EntryTables::perigee_altitude_rms_km_linear,
                        &EntryTables::perigee_altitude_rms_km_ci95);
}

Table TableV(const LunarReturnResults& r) {
  return PairEntryTable(r, "table5", "V", "RMS crossrange deviation", kSeedTableV,
                        std::size(kSeedTableV), &EntryTables::crossrange_rms_km,
                        &EntryTables::crossrange_rms_km_linear,
                        &EntryTables::crossrange_rms_km_ci95);
}

Table TableVI(const LunarReturnResults& r) {
  return DeviationAdjustmentTable(r, "table6", "VI", "RMS entry-range deviations", "km", 1, 1,
                                  kSeedTableVI, std::size(kSeedTableVI),
                                  &EntryTables::entry_range_deviation_rms_km,
                                  &EntryTables::entry_range_total_rms_km,
                                  &LawResult::entry_range_adjustment_rms_km, "Entry-range");
}

Table TableVII(const LunarReturnResults& r) {
  Table t = DeviationAdjustmentTable(r, "table7", "VII", "RMS landing-time deviations", "s", 2, 1,
                                     kSeedTableVII, std::size(kSeedTableVII),
                                     &EntryTables::landing_time_deviation_rms_s,
                                     &EntryTables::landing_time_total_rms_s,
                                     &LawResult::landing_time_adjustment_rms_s, "Landing-time");
  t.notes.push_back(
      "The seed heads its fixed-time-of-arrival column 'km'; the values are seconds.");
  return t;
}

Table ScheduleComparisonTable(const LunarReturnResults& base, const ScheduleComparison& cmp) {
  Table t;
  t.id = "schedule_comparison";
  t.title = fmt::format("Schedule comparison: {} vs {}", cmp.base_label, cmp.compared_label);
  t.stub_header = "Case, law";
  const std::string a = cmp.base_label, b = cmp.compared_label;
  t.columns = {{a, "m/s", 2, "Final correction"},    {b, "m/s", 2, "Final correction"},
               {a, "km", 2, "RMS perigee altitude"}, {b, "km", 2, "RMS perigee altitude"},
               {a, "m/s", 2, "Total correction"},    {b, "m/s", 2, "Total correction"},
               {"Total / FTA total of " + a, "", 2}};
  for (const CaseResult& ca : base.cases) {
    const CaseResult* cb = cmp.results ? FindCase(*cmp.results, ca.config.id) : nullptr;
    if (cb == nullptr) continue;
    for (bool fls : {false, true}) {
      const LawResult& la = fls ? ca.fls : ca.fta;
      const LawResult& lb = fls ? cb->fls : cb->fta;
      auto final_of = [](const LawResult& l) {
        return l.corrections_rms_mps.empty() ? Missing() : Num(l.corrections_rms_mps.back());
      };
      t.AddRow(ca.config.id + (fls ? " FLS" : " FTA"),
               {final_of(la), final_of(lb), Num(la.entry.perigee_altitude_rms_km),
                Num(lb.entry.perigee_altitude_rms_km), Num(la.total_rms_mps), Num(lb.total_rms_mps),
                Num(lb.total_rms_mps / ca.fta.total_rms_mps)});
    }
  }
  t.AddRow("1b FLS (seed)", {Num(kSeedRevisedFinalStandardMps), Num(kSeedRevisedFinalRevisedMps),
                             Num(kSeedRevisedPerigeeStandardKm), Num(kSeedRevisedPerigeeRevisedKm),
                             Missing(), Missing(), Missing()});
  t.notes.push_back(
      "The seed's finding (001, Results, 'Effect of changing observation and velocity correction "
      "schedule'): with eight Earth observations at half-hour intervals from 49.0 h and the "
      "final correction delayed to 53.0 h (4.6 h before entry), the RMS perigee-altitude error "
      "of fixed-landing-site guidance in case 1b fell from 2.11 to 1.57 km for a final correction "
      "of 0.53 instead of 0.26 m/s; the FLS total was about 62 % (1b) to 66 % (3b) of the FTA "
      "total of the standard schedule (last column).");
  const CaseResult* a1b = FindCase(base, "1b");
  const CaseResult* b1b = cmp.results ? FindCase(*cmp.results, "1b") : nullptr;
  if (a1b != nullptr && b1b != nullptr && !a1b->fls.corrections_rms_mps.empty() &&
      !b1b->fls.corrections_rms_mps.empty()) {
    t.notes.push_back(fmt::format(
        "lincov, case 1b FLS: perigee-altitude error {:.2f} -> {:.2f} km for a final correction "
        "{:.2f} -> {:.2f} m/s (seed: 2.11 -> 1.57 km, 0.26 -> 0.53 m/s).",
        a1b->fls.entry.perigee_altitude_rms_km, b1b->fls.entry.perigee_altitude_rms_km,
        a1b->fls.corrections_rms_mps.back(), b1b->fls.corrections_rms_mps.back()));
  }
  return t;
}

Table ConditioningTable(const LunarReturnScenario& scenario) {
  const std::vector<CorrectionConditioning> rows = ComputeConditioning(scenario);
  Table t;
  t.id = "conditioning";
  t.title = "Conditioning of the fixed-landing-site family at each correction";
  t.stub_header = "Correction";
  t.columns = {{"Time", "h", 1},
               {"Angle to −u_L", "deg", 2},
               {"σ1", "km/rad", 0, "Singular values of ψ1"},
               {"σ2", "km/rad", 0, "Singular values of ψ1"},
               {"σ3", "km/rad", 0, "Singular values of ψ1"},
               {"σ1/σ3", "", 0},
               {"Flag", "", 0}};
  for (const CorrectionConditioning& r : rows) {
    const Vector3d& sv = r.psi1_singular_values_km_per_rad;
    t.AddRow(std::to_string(r.number),
             {r.t_h, r.anti_site_angle_deg, sv(0), sv(1), sv(2), r.psi1_condition_number,
              r.flagged ? Cell{std::string("near-singular")} : Cell{std::string("")}});
  }
  t.notes.push_back(
      "Angle between the vehicle's reference position and the anti-site axis −u_L (u_L: the "
      "landing site's unit vector at the reference landing time), and the singular values of "
      "ψ1, the position block of ψ = Φ(t, t_p) ψ_p (seed 001 (A20), (A21)) with its t_L column "
      "per radian of the Earth's rotation (× 1/ω_E), so all three columns are km per radian: φ "
      "downrange, α about u_L, ω_E t_L. Flagged: angle under 5°.");
  t.notes.push_back(ConditioningNote(rows));
  return t;
}

// --- Seed vs fit vs default ---

namespace {

/// The acceptance tolerances of the seed fit: Table II corrections within 15 %, Tables IV-VII
/// within 25 % of the seed's printed value.
constexpr double kSeedFitTableIITolerance = 0.15;
constexpr double kSeedFitEntryTolerance = 0.25;

bool IsCorrectionCell(const SeedCell& c) {
  return c.table == "II" && c.quantity.find(" correction ") != std::string::npos;
}
bool IsEntryCell(const SeedCell& c) {
  return c.table == "IV" || c.table == "V" || c.table == "VI" || c.table == "VII";
}

/// How one run's cells meet the seed: misfit (mean ln^2 over cells with a positive value) and
/// the acceptance counts.
struct SeedFitScore {
  double misfit{0.0};
  int cells{0};
  int table2_within{0}, table2_cells{0};
  int entry_within{0}, entry_cells{0};
};

SeedFitScore Score(const std::vector<SeedCell>& cells) {
  SeedFitScore s;
  double sum = 0.0;
  for (const SeedCell& c : cells) {
    if (!c.value || *c.value <= 0.0 || c.seed <= 0.0) continue;
    const double ratio = *c.value / c.seed;
    sum += std::log(ratio) * std::log(ratio);
    ++s.cells;
    if (IsCorrectionCell(c)) {
      ++s.table2_cells;
      if (std::abs(ratio - 1.0) <= kSeedFitTableIITolerance) ++s.table2_within;
    }
    if (IsEntryCell(c)) {
      ++s.entry_cells;
      if (std::abs(ratio - 1.0) <= kSeedFitEntryTolerance) ++s.entry_within;
    }
  }
  s.misfit = s.cells > 0 ? sum / s.cells : 0.0;
  return s;
}

std::optional<double> CellOf(const std::vector<SeedCell>& cells, const SeedCell& like) {
  for (const SeedCell& c : cells) {
    if (c.table == like.table && c.case_id == like.case_id && c.quantity == like.quantity) {
      return c.value;
    }
  }
  return std::nullopt;
}

Cell RatioCell(const std::optional<double>& v, double seed) {
  return v && seed > 0.0 ? Cell{*v / seed} : Cell{};
}

/// One row of the seed-fit table: seed, fit, fit / seed, default, default / seed (a missing value
/// and its ratio print as missing). Built by push_back, not from a braced list of variants (GCC
/// 12's -Wmaybe-uninitialized misreads the latter).
std::vector<Cell> SeedFitRow(double seed, const std::optional<double>& fit,
                             const std::optional<double>& base) {
  std::vector<Cell> cells;
  cells.reserve(5);
  cells.push_back(Num(seed));
  cells.push_back(Opt(fit));
  cells.push_back(RatioCell(fit, seed));
  cells.push_back(Opt(base));
  cells.push_back(RatioCell(base, seed));
  return cells;
}

std::optional<double> Quotient(const std::optional<double>& a, const std::optional<double>& b) {
  if (!a || !b || *b == 0.0) return std::nullopt;
  return *a / *b;
}

}  // namespace

std::vector<SeedCell> SeedCells(const LunarReturnResults& r) {
  std::vector<SeedCell> out;
  auto add = [&](const char* table, const std::string& id, const std::string& quantity, double seed,
                 std::optional<double> value) {
    out.push_back({table, id, quantity, seed, value});
  };
  auto element = [](const auto& v, std::size_t i) -> std::optional<double> {
    if (i >= v.size()) return std::nullopt;
    return v[i];
  };
  for (const CaseResult& cr : r.cases) {
    const SeedTableIIRow* s = FindSeedRow(kSeedTableII, cr.config.id);
    if (s == nullptr) continue;
    for (const LawResult* law : {&cr.fta, &cr.fls}) {
      const bool fls = law == &cr.fls;
      const std::string name = fls ? "FLS" : "FTA";
      const double* seed = fls ? s->fls : s->fta;
      for (std::size_t k = 0; k < 3; ++k) {
        add("II", cr.config.id, fmt::format("{} correction {}", name, k + 1), seed[k],
            element(law->corrections_rms_mps, k));
      }
      add("II", cr.config.id, name + " total", seed[3], law->total_rms_mps);
    }
    add("II", cr.config.id, "FLS / FTA total", s->ratio, cr.fls_to_fta_total_ratio);
  }
  for (const CaseResult& cr : r.cases) {
    const SeedTableIIIRow* s = FindSeedRow(kSeedTableIII, cr.config.id);
    if (s == nullptr) continue;
    for (const LawResult* law : {&cr.fta, &cr.fls}) {
      const bool fls = law == &cr.fls;
      for (std::size_t k = 1; k < 3; ++k) {
        std::optional<double> v;
        if (k < law->previous_correction_error_rms_mps.size()) {
          v = law->previous_correction_error_rms_mps[k];
        }
        add("III", cr.config.id, fmt::format("{} correction {}", fls ? "FLS" : "FTA", k + 1),
            (fls ? s->fls : s->fta)[k - 1], v);
      }
    }
  }
  auto pair_table = [&](const char* table, const SeedPairRow* rows, std::size_t n,
                        double EntryTables::*rms) {
    for (const CaseResult& cr : r.cases) {
      for (std::size_t i = 0; i < n; ++i) {
        if (cr.config.id != rows[i].id) continue;
        add(table, cr.config.id, "FTA", rows[i].fta, cr.fta.entry.*rms);
        add(table, cr.config.id, "FLS", rows[i].fls, cr.fls.entry.*rms);
      }
    }
  };
  pair_table("IV", kSeedTableIV, std::size(kSeedTableIV), &EntryTables::perigee_altitude_rms_km);
  pair_table("V", kSeedTableV, std::size(kSeedTableV), &EntryTables::crossrange_rms_km);
  auto entry_table = [&](const char* table, const SeedEntryRow* rows, std::size_t n,
                         double EntryTables::*deviation, double EntryTables::*total,
                         std::optional<double> LawResult::*adjustment) {
    for (const CaseResult& cr : r.cases) {
      for (std::size_t i = 0; i < n; ++i) {
        if (cr.config.id != rows[i].id) continue;
        add(table, cr.config.id, "FTA total", rows[i].fta_total, cr.fta.entry.*total);
        add(table, cr.config.id, "FLS deviation", rows[i].fls_deviation, cr.fls.entry.*deviation);
        add(table, cr.config.id, "FLS adjustment", rows[i].fls_adjustment, cr.fls.*adjustment);
        add(table, cr.config.id, "FLS total", rows[i].fls_total, cr.fls.entry.*total);
      }
    }
  };
  entry_table("VI", kSeedTableVI, std::size(kSeedTableVI),
              &EntryTables::entry_range_deviation_rms_km, &EntryTables::entry_range_total_rms_km,
              &LawResult::entry_range_adjustment_rms_km);
  entry_table("VII", kSeedTableVII, std::size(kSeedTableVII),
              &EntryTables::landing_time_deviation_rms_s, &EntryTables::landing_time_total_rms_s,
              &LawResult::landing_time_adjustment_rms_s);
  return out;
}

Table SeedFitTable(const LunarReturnResults& fit, const SeedFitBaseline& baseline,
                   const std::optional<ScheduleComparison>& comparison) {
  Table t;
  t.id = "seed_fit";
  t.title = fmt::format("Seed vs fit vs default ({})", baseline.label);
  t.stub_header = "Table, case, cell";
  t.columns = {{"seed", "", 3, ""},
               {"fit", "", 3, ""},
               {"fit / seed", "", 2, ""},
               {"default", "", 3, ""},
               {"default / seed", "", 2, ""}};
  const std::vector<SeedCell> fit_cells = SeedCells(fit);
  const std::vector<SeedCell> base_cells =
      baseline.results != nullptr ? SeedCells(*baseline.results) : std::vector<SeedCell>{};
  for (const SeedCell& c : fit_cells) {
    const std::optional<double> b = CellOf(base_cells, c);
    t.AddRow(fmt::format("{} {} {}", c.table, c.case_id, c.quantity),
             SeedFitRow(c.seed, c.value, b));
  }
  // Trend checks: 3a over 1a of the first corrections and of FLS/FTA (the seed's "ranges from 52
  // percent ... to 64 percent"), both runs.
  auto trend = [&](const std::string& label, const std::string& quantity) {
    const SeedCell a{"II", "3a", quantity, 0.0, std::nullopt};
    const SeedCell b{"II", "1a", quantity, 0.0, std::nullopt};
    std::optional<double> seed_a, seed_b;
    for (const SeedCell& c : fit_cells) {
      if (c.case_id == "3a" && c.quantity == quantity) seed_a = c.seed;
      if (c.case_id == "1a" && c.quantity == quantity) seed_b = c.seed;
    }
    const std::optional<double> seed = Quotient(seed_a, seed_b);
    if (!seed) return;
    const std::optional<double> f = Quotient(CellOf(fit_cells, a), CellOf(fit_cells, b));
    const std::optional<double> d = Quotient(CellOf(base_cells, a), CellOf(base_cells, b));
    t.AddRow(label, SeedFitRow(*seed, f, d));
  };
  trend("Trend 3a / 1a FTA correction 1", "FTA correction 1");
  trend("Trend 3a / 1a FLS correction 1", "FLS correction 1");
  trend("Trend 3a / 1a FLS / FTA total", "FLS / FTA total");
  if (comparison && comparison->results != nullptr) {
    // 001, "Effect of changing observation and velocity correction schedule", case 1b FLS.
    const CaseResult* standard = FindCase(fit, "1b");
    const CaseResult* revised = FindCase(*comparison->results, "1b");
    if (standard != nullptr && revised != nullptr) {
      const std::optional<double> f = Quotient(revised->fls.entry.perigee_altitude_rms_km,
                                               standard->fls.entry.perigee_altitude_rms_km);
      const double seed = kSeedRevisedPerigeeRevisedKm / kSeedRevisedPerigeeStandardKm;
      t.AddRow(fmt::format("Trend 1b FLS perigee altitude, revised ({}) / standard",
                           comparison->compared_label),
               SeedFitRow(seed, f, std::nullopt));
      t.AddRow("Trend 1b FLS perigee altitude, revised schedule, km",
               SeedFitRow(kSeedRevisedPerigeeRevisedKm, revised->fls.entry.perigee_altitude_rms_km,
                          std::nullopt));
    }
  }
  const SeedFitScore sf = Score(fit_cells);
  const SeedFitScore sd = Score(base_cells);
  t.notes.push_back(
      "Every printed cell of 001 Tables II-VII (case ids as printed, 'la' read as '1a'; Table "
      "VII's "
      "FTA column in s, DESIGN.md): the seed's value, this run's (fit) and the baseline config's "
      "(default) with their ratios to the seed. Tables IV-VII: the App. D Monte Carlo RMS, as the "
      "seed printed; Table III: the (C16) term. Units: m/s (II, III), km (IV-VI), s (VII); ratios "
      "and trends are dimensionless.");
  auto score_text = [](const char* who, const SeedFitScore& s) {
    return fmt::format(
        "{}: log-ratio misfit {:.4f} (mean of ln(value / seed)^2 over {} cells); Table II "
        "corrections within {:.0f} % of the seed: {} of {}; Tables IV-VII within {:.0f} %: {} of "
        "{}.",
        who, s.misfit, s.cells, kSeedFitTableIITolerance * 100.0, s.table2_within, s.table2_cells,
        kSeedFitEntryTolerance * 100.0, s.entry_within, s.entry_cells);
  };
  t.notes.push_back(score_text("Fit", sf));
  if (baseline.results != nullptr) t.notes.push_back(score_text("Default", sd));
  t.notes.push_back(
      "Trends: 3a / 1a of Table II cells (the first correction grows like sqrt(kσ) = 10; FLS/FTA "
      "0.52 -> 0.64); with a schedule comparison, the revised schedule's case 1b FLS perigee "
      "altitude (001: 2.11 -> 1.57 km). docs/seed_reconstruction.md explains the fitted "
      "readings.");
  return t;
}

std::vector<Table> LunarReturnTables(const LunarReturnResults& r,
                                     const std::optional<ScheduleComparison>& comparison,
                                     const std::optional<SeedFitBaseline>& seed_fit) {
  std::vector<Table> tables = {
      TableII(r), TableIISeedComparison(r), TableIII(r), TableIV(r), TableV(r), TableVI(r),
      TableVII(r)};
  // A run on the augmented state (error_states, a mistuned filter): its budget and claims.
  for (Table& t : ErrorBudgetTables(r)) tables.push_back(std::move(t));
  for (Table& t : FilterClaimTables(r)) tables.push_back(std::move(t));
  if (comparison) tables.push_back(ScheduleComparisonTable(r, *comparison));
  if (seed_fit) tables.push_back(SeedFitTable(r, *seed_fit, comparison));
  if (r.geometry) tables.push_back(GeometryTable(*r.geometry));
  return tables;
}

}  // namespace lincov
