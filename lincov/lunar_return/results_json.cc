#include "lincov/lunar_return/results_json.h"

#include <cmath>
#include <string>
#include <utility>

#include "lincov/lunar_return/conditioning.h"
#include "models/constants.h"
#include "models/time_scales.h"

namespace lincov {
namespace c = lincov::constants;
namespace {

/// The scenario kind of results.json (the config's `scenario:` key).
constexpr const char* kLunarReturnKind = "lunar_return";

double Jd(double t_tdb) { return c::kJ2000Jd + t_tdb / c::kSecondsPerDay; }

nlohmann::json Optional(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

/// Tables IV-VII keys of one EntryTables (issue 4 item 5), each with `suffix` ("" or "_c4").
void EntryJson(const EntryTables& e, const std::string& suffix, nlohmann::json* j) {
  auto put = [&](const std::string& key, double rms, double linear,
                 const std::pair<double, double>& ci) {
    (*j)[key + suffix] = rms;
    (*j)[key + "_linear" + suffix] = linear;
    (*j)[key + "_ci95" + suffix] = {ci.first, ci.second};
  };
  put("perigee_altitude_rms_km", e.perigee_altitude_rms_km, e.perigee_altitude_rms_km_linear,
      e.perigee_altitude_rms_km_ci95);
  put("crossrange_rms_km", e.crossrange_rms_km, e.crossrange_rms_km_linear,
      e.crossrange_rms_km_ci95);
  put("entry_range_deviation_rms_km", e.entry_range_deviation_rms_km,
      e.entry_range_deviation_rms_km_linear, e.entry_range_deviation_rms_km_ci95);
  put("entry_range_total_rms_km", e.entry_range_total_rms_km, e.entry_range_total_rms_km_linear,
      e.entry_range_total_rms_km_ci95);
  put("landing_time_deviation_rms_s", e.landing_time_deviation_rms_s,
      e.landing_time_deviation_rms_s_linear, e.landing_time_deviation_rms_s_ci95);
  put("landing_time_total_rms_s", e.landing_time_total_rms_s, e.landing_time_total_rms_s_linear,
      e.landing_time_total_rms_s_ci95);
  (*j)["entry_samples" + suffix] = e.entry_samples;
  (*j)["entry_samples_failed" + suffix] = e.entry_samples_failed;
  (*j)["entry_first_failure" + suffix] =
      e.entry_samples_failed > 0 ? nlohmann::json(e.entry_first_failure) : nlohmann::json(nullptr);
}

std::vector<double> Flat(const Matrix6d& m) { return std::vector<double>(m.data(), m.data() + 36); }

/// The augmented state's additions (lincov/engine/augmented_engine.h): error states, the budget
/// by source (mean squares, so that they add: km^2/s^2 -> (m/s)^2 per correction; the terminal
/// 6x6 shares column-major in km^2 .. km^2/s^2) and the filter's claims vs the truth.
nlohmann::json AugmentedJson(const AugmentedLawResult& a) {
  nlohmann::json j;
  nlohmann::json states = nlohmann::json::array();
  for (const ErrorStateInfo& e : a.error_states) {
    const char* treatment = e.treatment == FilterTreatment::kEstimated    ? "estimated"
                            : e.treatment == FilterTreatment::kConsidered ? "considered"
                                                                          : "ignored";
    states.push_back(
        {{"name", e.name}, {"source", e.source}, {"unit", e.unit}, {"filter", treatment}});
  }
  j["error_states"] = states;
  nlohmann::json budget = nlohmann::json::array();
  const double mps2 = c::kMetersPerKm * c::kMetersPerKm;
  for (const AugmentedBudgetSource& b : a.budget) {
    std::vector<double> ms;
    for (const Matrix3d& cn : b.C) ms.push_back(cn.trace() * mps2);
    budget.push_back({{"source", b.name},
                      {"correction_mean_square_mps2", ms},
                      {"w_after_final_correction", Flat(b.W_after_last)},
                      {"w_end", Flat(b.W_end)},
                      {"w_c4_end", Flat(b.W_c4_end)},
                      {"p_end", Flat(b.P_end)}});
  }
  j["budget"] = budget;
  nlohmann::json claims = nlohmann::json::array();
  auto claim = [](const FilterClaim& f) {
    return nlohmann::json{{"correction", f.number},
                          {"t_h", f.t_h},
                          {"p_claimed", Flat(f.P_claimed)},
                          {"p_true", Flat(f.P_true)}};
  };
  for (const FilterClaim& f : a.claims) claims.push_back(claim(f));
  j["claims"] = claims;
  j["claim_entry"] = claim(a.claim_end);
  return j;
}

nlohmann::json LawJson(const LawResult& r) {
  nlohmann::json j;
  j["corrections_rms_mps"] = r.corrections_rms_mps;
  j["total_rms_mps"] = r.total_rms_mps;
  nlohmann::json prev = nlohmann::json::array(), exact = nlohmann::json::array();
  for (const auto& v : r.previous_correction_error_rms_mps) prev.push_back(Optional(v));
  for (const auto& v : r.previous_correction_error_exact_rms_mps) exact.push_back(Optional(v));
  j["previous_correction_error_rms_mps"] = prev;
  j["previous_correction_error_exact_rms_mps"] = exact;
  if (r.law == "fls") {
    j["entry_range_adjustment_rms_km"] = Optional(r.entry_range_adjustment_rms_km);
    j["landing_time_adjustment_rms_s"] = Optional(r.landing_time_adjustment_rms_s);
    j["entry_range_adjustment_from_w_rms_km"] = Optional(r.entry_range_adjustment_from_w_rms_km);
    j["landing_time_adjustment_from_w_rms_s"] = Optional(r.landing_time_adjustment_from_w_rms_s);
    j["entry_range_adjustment_estimate_rms_km"] =
        Optional(r.entry_range_adjustment_estimate_rms_km);
    j["landing_time_adjustment_estimate_rms_s"] =
        Optional(r.landing_time_adjustment_estimate_rms_s);
    j["first_correction_entry_range_adjustment_rms_km"] =
        Optional(r.first_correction_entry_range_adjustment_rms_km);
    j["first_correction_landing_time_adjustment_rms_s"] =
        Optional(r.first_correction_landing_time_adjustment_rms_s);
  }
  EntryJson(r.entry, "", &j);
  if (r.entry_c4) EntryJson(*r.entry_c4, "_c4", &j);
  nlohmann::json history = nlohmann::json::array();
  for (const HistoryRecord& h : r.engine.history) {
    history.push_back({{"t_h", h.t_h},
                       {"event", h.event},
                       {"obs_index", h.obs_index},
                       {"est_pos_rms_km", h.est_pos_rms_km},
                       {"est_vel_rms_mps", h.est_vel_rms_kms * c::kMetersPerKm},
                       {"disp_pos_rms_km", h.disp_pos_rms_km},
                       {"disp_vel_rms_mps", h.disp_vel_rms_kms * c::kMetersPerKm}});
  }
  j["history"] = history;
  j["psd_warnings"] = r.engine.psd_warnings;
  if (r.augmented) j["augmented"] = AugmentedJson(*r.augmented);
  return j;
}

}  // namespace

nlohmann::json TrajectoryJson(const LunarReturnScenario& s) {
  const transition::LunarReturnReference& r = s.reference;
  nlohmann::json j;
  j["tei_epoch_tdb_jd"] = Jd(r.tei_time);
  j["tei_epoch_utc"] = models::TdbSecondsToIso(r.tei_time, "UTC");
  j["pericynthion_altitude_km"] = r.pericynthion_altitude_km;
  j["tof_tei_to_entry_h"] = (r.entry_time - r.tei_time) / c::kSecondsPerHour;
  j["tof_tei_to_perigee_h"] = (r.perigee_time - r.tei_time) / c::kSecondsPerHour;
  j["vacuum_perigee_altitude_km"] = r.perigee_radius_km - c::kRadiusEarth;
  j["vacuum_perigee_radius_km"] = r.perigee_radius_km;
  j["perigee_speed_kms"] = r.perigee_speed;
  j["entry_radius_km"] = r.entry_state.head<3>().norm();
  j["entry_speed_kms"] = r.entry_state.tail<3>().norm();
  j["landing_lat_deg"] = s.spec.site.geodetic_latitude_rad * c::kRadToDeg;
  j["landing_lon_deg"] = s.spec.site.east_longitude_rad * c::kRadToDeg;
  j["entry_range_angle_rad"] = r.entry_range_angle;
  j["azimuth_deg"] = r.azimuth * c::kRadToDeg;
  j["ceres_iterations"] = r.ceres_iterations;
  j["ceres_final_cost_km2"] = r.ceres_final_cost;
  j["ceres_report"] = r.ceres_report;
  // reference.oem: where the reference came from and how far our dynamics drift from it.
  j["source"] = s.oem_drift ? "oem" : "targeted";
  if (s.oem_drift) {
    j["oem_file"] = s.config.reference.oem_states->path;
    j["oem_ref_frame"] = s.config.reference.oem_states->ref_frame;
    j["oem_time_system"] = s.config.reference.oem_states->time_system;
    j["oem_drift_at_entry_km"] = s.oem_drift->at_entry_km;
    j["oem_drift_max_km"] = s.oem_drift->max_km;
    j["oem_drift_velocity_at_entry_kms"] = s.oem_drift->velocity_at_entry_kms;
    j["oem_segment"] = s.config.reference.oem_states->segment;
    j["oem_local_error_mps"] = s.oem_drift->local_error_kms * c::kMetersPerKm;
    j["oem_local_arcs"] = s.oem_drift->arcs;
    j["oem_max_local_error_mps"] = s.config.reference.oem_max_local_error_mps;
    j["oem_notes"] = s.config.reference.oem_states->notes;
  }
  j["tei_state_gcrs"] = std::vector<double>(r.tei_state.data(), r.tei_state.data() + 6);
  j["tei_speed_relative_to_moon_kms"] = r.tei_speed_mci;
  j["tei_position_angle_rad"] = r.tei_position_angle;
  j["entry_time_tdb_jd"] = Jd(r.entry_time);
  j["entry_state_gcrs"] = std::vector<double>(r.entry_state.data(), r.entry_state.data() + 6);
  j["perigee_time_tdb_jd"] = Jd(r.perigee_time);
  j["perigee_state_gcrs"] = std::vector<double>(r.perigee_state.data(), r.perigee_state.data() + 6);
  j["landing_time_tdb_jd"] = Jd(r.landing_time);
  j["landing_time_utc"] = models::TdbSecondsToIso(r.landing_time, "UTC");
  j["landing_declination_deg"] = r.landing_declination * c::kRadToDeg;
  j["landing_site_unit_gcrs"] =
      std::vector<double>(r.landing_site_unit_gcrs.data(), r.landing_site_unit_gcrs.data() + 3);
  j["entry_to_landing_flight_time_s"] = r.landing_time - r.entry_time;
  return j;
}

nlohmann::json ResultsJson(const LunarReturnScenario& s, const LunarReturnResults& res) {
  nlohmann::json j = ResultsEnvelope(kLunarReturnKind, s.config.name);
  j["scenario"] = s.config.name;
  j["reference"] = TrajectoryJson(s);
  nlohmann::json cases = nlohmann::json::array();
  for (const CaseResult& cr : res.cases) {
    nlohmann::json cj;
    cj["id"] = cr.config.id;
    cj["k_sigma"] = cr.config.k_sigma;
    cj["mechanization_errors"] = cr.config.mechanization_errors;
    cj["injection"] = cr.config.injection == InjectionKind::kStandard ? "standard" : "spherical";
    cj["fta"] = LawJson(cr.fta);
    cj["fls"] = LawJson(cr.fls);
    cj["fls_to_fta_total_ratio"] = cr.fls_to_fta_total_ratio;
    cases.push_back(cj);
  }
  j["cases"] = cases;
  nlohmann::json fig = nlohmann::json::array();
  for (const Figure1Point& p : res.figure1) {
    fig.push_back({{"obs_index", p.obs_index}, {"ratio_3a_over_1a", p.ratio_3a_over_1a}});
  }
  j["figure1"] = fig;
  nlohmann::json cond = nlohmann::json::array();
  for (const CorrectionConditioning& r : ComputeConditioning(s)) {
    const Vector3d& sv = r.psi1_singular_values_km_per_rad;
    cond.push_back({{"correction", r.number},
                    {"t_h", r.t_h},
                    {"anti_site_angle_deg", r.anti_site_angle_deg},
                    {"psi1_singular_values_km_per_rad", {sv(0), sv(1), sv(2)}},
                    {"psi1_condition_number", r.psi1_condition_number},
                    {"flagged", r.flagged}});
  }
  j["conditioning"] = cond;
  j["conditioning_flag_deg"] = kAntiSiteFlagDeg;
  if (res.geometry) {
    const GeometryStudy& g = *res.geometry;
    nlohmann::json pts = nlohmann::json::array();
    for (const GeometryPoint& p : g.points) {
      nlohmann::json pj;
      pj["entry_range_angle_rad"] = p.phi_rad;
      pj["error"] = p.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.error);
      if (p.error.empty()) {
        pj["landing_lon_deg"] = p.landing_longitude_deg;
        pj["tei_epoch_utc"] = p.tei_epoch_utc;
        pj["min_anti_site_angle_deg"] = p.min_anti_site_angle_deg;
      }
      nlohmann::json cs = nlohmann::json::array();
      for (const GeometryCase& gc : p.cases) {
        cs.push_back(
            {{"id", gc.id},
             {"fta_total_rms_mps", gc.fta_total_rms_mps},
             {"fls_total_rms_mps", gc.fls_total_rms_mps},
             {"fls_to_fta_total_ratio", gc.fls_to_fta_total_ratio},
             {"fls_to_fta_first_ratio", gc.fls_to_fta_first_ratio},
             {"fta_perigee_altitude_rms_km_linear", gc.fta_perigee_altitude_rms_km_linear},
             {"fls_perigee_altitude_rms_km_linear", gc.fls_perigee_altitude_rms_km_linear}});
      }
      pj["cases"] = cs;
      pts.push_back(pj);
    }
    j["geometry"] = {{"landing_lat_deg", g.latitude_deg},
                     {"entry_range_angle_min_rad", g.range.lo},
                     {"entry_range_angle_max_rad", g.range.hi},
                     {"reference_entry_range_angle_rad", g.reference_phi_rad},
                     {"points", pts}};
  }
  return j;
}

}  // namespace lincov
