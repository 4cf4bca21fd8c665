#include "lincov/lunar_return/geometry_study.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include "lincov/engine/covariance_map.h"
#include "lincov/engine/engine.h"
#include "lincov/engine/guidance_law.h"
#include "lincov/lunar_return/conditioning.h"
#include "lincov/lunar_return/entry_phase.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/sampling/parallel_for.h"
#include "lincov/scenario/report_writer.h"  // CheckCancel
#include "models/constants.h"
#include "models/time_scales.h"
#include "transition/return_geometry.h"

namespace lincov {
namespace c = lincov::constants;
namespace {

/// The targeting's range of phi (transition/return_geometry: (0.05, 1.5) rad).
constexpr double kPhiMinRad = 0.05;
constexpr double kPhiMaxRad = 1.5;
/// Epoch step of the range scan, h: as transition/return_geometry's latitude scan (the plane's
/// latitudes move with the Moon only, < 0.3 deg/h, so < 0.1 deg per step).
constexpr double kScanStepH = 0.25;
/// Seed 001 values the figures and the table's seed row show: Table II case 1a FLS/FTA total
/// ratio, and Table IV case 1b RMS perigee-altitude error, FTA and FLS, km.
constexpr double kSeedRatio1a = 0.52;
constexpr double kSeedRatio1b = 0.54;
constexpr double kSeedRatio3a = 0.64;
constexpr double kSeedRatio1c = 0.70;
constexpr double kSeedFirstRatio1a = 0.94 / 1.37;
constexpr double kSeedPerigee1bFtaKm = 1.50;
constexpr double kSeedPerigee1bFlsKm = 2.11;
/// The case whose first-correction ratio and perigee-altitude errors the table shows.
constexpr char kFirstRatioCase[] = "1a";
constexpr char kPerigeeCase[] = "1b";

/// Roots phi in (0, pi) of K . u(phi) = sin(lat): phi0 -/+ d (branch 0 northbound, 1 southbound).
std::array<double, 2> LatitudeRoots(const transition::CarriedEntry& e, const Vector3d& pole,
                                    double sin_lat) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  const double a = pole.dot(e.u_e), b = pole.dot(e.n.cross(e.u_e));
  const double r = std::hypot(a, b);
  if (std::abs(sin_lat) > r) return {kNan, kNan};
  const double phi0 = std::atan2(b, a), d = std::acos(sin_lat / r);
  std::array<double, 2> out{};
  for (int branch = 0; branch < 2; ++branch) {
    const double phi = std::remainder(branch == 0 ? phi0 - d : phi0 + d, 2.0 * c::kPi);
    out[branch] = phi > 0.0 ? phi : kNan;
  }
  return out;
}

const CaseConfig* FindConfigCase(const ScenarioConfig& cfg, const std::string& id) {
  for (const CaseConfig& cc : cfg.cases) {
    if (cc.id == id) return &cc;
  }
  return nullptr;
}

/// Linearized RMS perigee-altitude error, km, from W (6x6) just after the final correction.
double PerigeeLinear(const Matrix46d& J, const Matrix6d& W) {
  return std::sqrt(std::max(MappedVariances(J, W)(0), 0.0));
}

GeometryPoint RunPoint(const LunarReturnScenario& like, double phi) {
  const ScenarioConfig& base = like.config;
  GeometryPoint p;
  p.phi_rad = phi;
  ScenarioConfig cfg = base;
  cfg.reference.landing_longitude_deg.reset();
  cfg.reference.entry_range_angle_rad = phi;
  cfg.cases.clear();
  for (const std::string& id : GeometryStudyCases()) {
    if (const CaseConfig* cc = FindConfigCase(base, id)) cfg.cases.push_back(*cc);
  }
  LunarReturnScenario sc;
  try {
    sc = BuildLunarReturn(cfg, nullptr, &like);
  } catch (const std::exception& e) {
    p.error = e.what();
    return p;
  }
  p.landing_longitude_deg = sc.reference.landing_longitude_rad * c::kRadToDeg;
  p.tei_epoch_utc = models::TdbSecondsToIso(sc.reference.tei_time, "UTC", 0);
  p.min_anti_site_angle_deg = std::numeric_limits<double>::infinity();
  for (const CorrectionConditioning& row : ComputeConditioning(sc)) {
    p.min_anti_site_angle_deg = std::min(p.min_anti_site_angle_deg, row.anti_site_angle_deg);
  }
  const FixedTimeOfArrival fta(*sc.table, sc.t_perigee());
  const FixedLandingSite fls(*sc.table, sc.t_perigee(), sc.psi_p);
  std::optional<Matrix46d> J;  // one Jacobian per geometry, at the final correction
  for (const CaseConfig& cc : cfg.cases) {
    GeometryCase g;
    g.id = cc.id;
    const EngineResult a = RunCaseEngine(sc, cc, fta, WUpdate::kC4);
    const EngineResult b = RunCaseEngine(sc, cc, fls, cfg.guidance.fls_w_update);
    if (a.corrections.empty() || b.corrections.empty()) continue;
    for (const CorrectionRecord& r : a.corrections) g.fta_total_rms_mps += r.rms_kms;
    for (const CorrectionRecord& r : b.corrections) g.fls_total_rms_mps += r.rms_kms;
    g.fls_to_fta_total_ratio = g.fls_total_rms_mps / g.fta_total_rms_mps;
    g.fls_to_fta_first_ratio = b.corrections.front().rms_kms / a.corrections.front().rms_kms;
    g.fta_total_rms_mps *= c::kMetersPerKm;
    g.fls_total_rms_mps *= c::kMetersPerKm;
    if (!J) {
      const double t = a.corrections.back().t;
      J = EntryJacobian(t, sc.table->State(t), *sc.dynamics.earth, sc.spec.site);
    }
    g.fta_perigee_altitude_rms_km_linear = PerigeeLinear(*J, a.corrections.back().W_after.matrix);
    g.fls_perigee_altitude_rms_km_linear = PerigeeLinear(*J, b.corrections.back().W_after.matrix);
    p.cases.push_back(g);
  }
  return p;
}

const GeometryCase* FindGeometryCase(const GeometryPoint& p, const std::string& id) {
  for (const GeometryCase& g : p.cases) {
    if (g.id == id) return &g;
  }
  return nullptr;
}

}  // namespace

PhiRange ReachablePhiRange(const LunarReturnScenario& s) {
  const transition::LunarReturnReference& ref = s.reference;
  const models::EphemerisTable& eph = *s.dynamics.ephemeris;
  const Vector3d& pole = s.dynamics.earth->Pole();
  const double base_h = (ref.tei_time - s.spec.tei_epoch_guess_tdb) / c::kSecondsPerHour;
  const transition::CarriedReturn carried =
      transition::CarryReturn(eph, ref.tei_time, ref.entry_time, ref.entry_state, base_h);
  const double sin_lat = std::sin(s.spec.site.geocentric_latitude_rad);
  // The reference's branch: the root at its own epoch nearest its own phi.
  const std::array<double, 2> own =
      LatitudeRoots(transition::CarriedAt(carried, eph, base_h), pole, sin_lat);
  int branch = 0;
  if (!std::isfinite(own[0]) ||
      (std::isfinite(own[1]) &&
       std::abs(own[1] - ref.entry_range_angle) < std::abs(own[0] - ref.entry_range_angle))) {
    branch = 1;
  }
  PhiRange range{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  const double w = s.spec.epoch_search_window_s / c::kSecondsPerHour;
  const int steps = static_cast<int>(std::floor(2.0 * w / kScanStepH));
  for (int k = 0; k <= steps; ++k) {
    const double phi = LatitudeRoots(transition::CarriedAt(carried, eph, -w + k * kScanStepH), pole,
                                     sin_lat)[branch];
    if (!std::isfinite(phi)) continue;
    range.lo = std::min(range.lo, phi);
    range.hi = std::max(range.hi, phi);
  }
  range.lo = std::max(range.lo, kPhiMinRad);
  range.hi = std::min(range.hi, kPhiMaxRad);
  return range;
}

GeometryStudy RunGeometryStudy(const LunarReturnScenario& s, int threads,
                               const std::atomic<bool>* cancel) {
  GeometryStudy study;
  study.latitude_deg = s.spec.site.geodetic_latitude_rad * c::kRadToDeg;
  study.reference_phi_rad = s.reference.entry_range_angle;
  study.range = ReachablePhiRange(s);
  const int n = s.config.report.geometry_points;
  study.points.resize(n);
  const double step = (study.range.hi - study.range.lo) / n;
  ParallelFor(n, std::max(threads, 1), [&](int k) {
    CheckCancel(cancel);
    study.points[k] = RunPoint(s, study.range.lo + (k + 0.5) * step);
  });
  CheckCancel(cancel);
  return study;
}

reports::Table GeometryTable(const GeometryStudy& study) {
  reports::Table t;
  t.id = "geometry";
  t.title = fmt::format(
      "Reference geometry: FLS/FTA ratios and perigee-altitude error against the entry range "
      "angle φ at latitude {:.1f}°",
      study.latitude_deg);
  t.stub_header = "φ (rad)";
  t.columns = {{"Longitude", "deg", 2, "Reference"},
               {"TEI (UTC)", "", 0, "Reference"},
               {"Min. angle to −u_L", "deg", 1, "Reference"}};
  for (const std::string& id : GeometryStudyCases()) {
    t.columns.push_back({id, "", 2, "FLS/FTA total"});
  }
  t.columns.push_back({std::string(kFirstRatioCase) + " first", "", 2, "FLS/FTA"});
  t.columns.push_back({"FTA", "km", 2, std::string("Perigee altitude, ") + kPerigeeCase});
  t.columns.push_back({"FLS", "km", 2, std::string("Perigee altitude, ") + kPerigeeCase});
  auto opt = [](const GeometryCase* g, double GeometryCase::*m) {
    return g ? reports::Cell{g->*m} : reports::Cell{};
  };
  for (const GeometryPoint& p : study.points) {
    const std::string label = fmt::format("{:.3f}", p.phi_rad);
    if (!p.error.empty()) {
      std::vector<reports::Cell> cells(t.columns.size());
      cells[1] = std::string("not targeted");
      t.AddRow(label, cells);
      t.notes.push_back(fmt::format("φ = {}: {}", label, p.error));
      continue;
    }
    std::vector<reports::Cell> cells = {p.landing_longitude_deg, p.tei_epoch_utc,
                                        p.min_anti_site_angle_deg};
    for (const std::string& id : GeometryStudyCases()) {
      cells.push_back(opt(FindGeometryCase(p, id), &GeometryCase::fls_to_fta_total_ratio));
    }
    cells.push_back(
        opt(FindGeometryCase(p, kFirstRatioCase), &GeometryCase::fls_to_fta_first_ratio));
    const GeometryCase* pc = FindGeometryCase(p, kPerigeeCase);
    cells.push_back(opt(pc, &GeometryCase::fta_perigee_altitude_rms_km_linear));
    cells.push_back(opt(pc, &GeometryCase::fls_perigee_altitude_rms_km_linear));
    t.AddRow(label, cells);
  }
  t.AddRow("seed 001", {reports::Cell{}, reports::Cell{}, reports::Cell{}, kSeedRatio1a,
                        kSeedRatio1b, kSeedRatio3a, kSeedRatio1c, kSeedFirstRatio1a,
                        kSeedPerigee1bFtaKm, kSeedPerigee1bFlsKm});
  t.notes.insert(
      t.notes.begin(),
      fmt::format(
          "Each row re-targets the reference with reference.entry_range_angle_rad = φ at the "
          "config's latitude (the targeting solves for the site's longitude and the TEI epoch), "
          "over the range {:.3f}–{:.3f} rad that the return plane reaches in the TEI epoch window "
          "on the branch of this report's reference (φ = {:.3f} rad). Engine values; the "
          "perigee-altitude error is the linearized value (Table IV's linear column), no App. D "
          "sampling. The seed's row: Table II ratios, case 1a's first correction 0.94 / 1.37, "
          "Table IV case 1b. Small angles to −u_L (lincov/conditioning: under 5° the FLS "
          "family loses its azimuth freedom) go with ratios near 1.",
          study.range.lo, study.range.hi, study.reference_phi_rad));
  return t;
}

std::vector<reports::Figure> GeometryFigures(const GeometryStudy& study) {
  std::vector<reports::Figure> figs;
  reports::Figure f;
  f.name = "geometry_ratio";
  f.title =
      fmt::format("FLS/FTA total RMS correction against φ, latitude {:.1f}°", study.latitude_deg);
  f.x = {"Entry range angle φ", "rad"};
  f.y = {"FLS total / FTA total", ""};
  for (const std::string& id : GeometryStudyCases()) {
    reports::Series s{"case " + id, {}, {}, reports::SeriesStyle::kLinesPoints};
    for (const GeometryPoint& p : study.points) {
      const GeometryCase* g = FindGeometryCase(p, id);
      s.x.push_back(p.phi_rad);
      s.y.push_back(g ? g->fls_to_fta_total_ratio : std::numeric_limits<double>::quiet_NaN());
    }
    if (std::any_of(s.y.begin(), s.y.end(), [](double y) { return std::isfinite(y); })) {
      f.series.push_back(std::move(s));
    }
  }
  if (f.series.empty()) return figs;
  f.series.push_back({"seed 001, case 1a: 0.52",
                      {study.range.lo, study.range.hi},
                      {kSeedRatio1a, kSeedRatio1a},
                      reports::SeriesStyle::kLines});
  f.markers.push_back({study.reference_phi_rad, "this report's reference"});
  figs.push_back(std::move(f));

  reports::Figure g;
  g.name = "geometry_perigee";
  g.title = fmt::format("RMS perigee-altitude error (linear), case {}, against φ", kPerigeeCase);
  g.x = {"Entry range angle φ", "rad"};
  g.y = {"RMS perigee-altitude error", "km"};
  reports::Series a{"FTA", {}, {}, reports::SeriesStyle::kLinesPoints};
  reports::Series b{"FLS", {}, {}, reports::SeriesStyle::kLinesPoints};
  for (const GeometryPoint& p : study.points) {
    const GeometryCase* pc = FindGeometryCase(p, kPerigeeCase);
    constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
    a.x.push_back(p.phi_rad);
    b.x.push_back(p.phi_rad);
    a.y.push_back(pc ? pc->fta_perigee_altitude_rms_km_linear : kNan);
    b.y.push_back(pc ? pc->fls_perigee_altitude_rms_km_linear : kNan);
  }
  if (std::any_of(a.y.begin(), a.y.end(), [](double y) { return std::isfinite(y); })) {
    g.series.push_back(std::move(a));
    g.series.push_back(std::move(b));
    g.series.push_back({"seed 001, 1b FTA: 1.50 km",
                        {study.range.lo, study.range.hi},
                        {kSeedPerigee1bFtaKm, kSeedPerigee1bFtaKm},
                        reports::SeriesStyle::kLines});
    g.series.push_back({"seed 001, 1b FLS: 2.11 km",
                        {study.range.lo, study.range.hi},
                        {kSeedPerigee1bFlsKm, kSeedPerigee1bFlsKm},
                        reports::SeriesStyle::kLines});
    g.markers.push_back({study.reference_phi_rad, "this report's reference"});
    figs.push_back(std::move(g));
  }
  return figs;
}

}  // namespace lincov
