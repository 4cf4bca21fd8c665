#pragma once
// The circumlunar run of seed 000 (Levine 1963) end to end: the reference, the sighting plan,
// per procedure the linear analysis (lincov/circumlunar_analysis.h) and the whole-flight Monte
// Carlo (lincov/circumlunar_monte_carlo.h), and their report: Tables 2-5 and 6-9 analogs beside
// the seed's five runs, the perfect-case corrections, the point-3 rule on each side of its
// threshold, the sec. 7 time-coefficient study, figures, results.json.
//
// results.json keys (stable, issue 8): procedures[] with id ("1".."4", "rule"),
// perfect_corrections_mph (6), corrections_rms_mph (6, linear), corrections_rms_mc_mph (6),
// total_rms_mph, total_rms_mc_mph, and terminal {perigee_time_h, perigee_radius_mi,
// radial_velocity_mph, heading_error_deg, range_to_target_mi, inclination_deg, perigee_lat_deg,
// perigee_lon_deg, and the same keys with _mc} (RMS). Issue 14: reference.geometry_input
// ("landing_longitude" or "perigee_to_site_angle"), reference.landing_latitude_deg /
// landing_longitude_deg (the solved longitude when alpha0 is given), conditioning {flag_within_deg,
// meaning, any_flagged, points[] {point, r0_to_site_deg, from_180_deg, flagged}}, and
// geometry_study {latitude_deg, band {branch, lo_deg, hi_deg}, procedure, points[] {alpha0_deg,
// ok, failure, tli_utc, landing_longitude_deg, r0_to_site_deg (3), linear_rms_mph (3),
// mc_rms_mph (3), mc_ci95_mph (3 pairs), mc_over_linear (3), mc_samples, mc_failed}}.
//
// The scenario text (ScenarioParagraphs) explains the reference geometry and its conditioning.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lincov/circumlunar/circumlunar_figures.h"  // CircumlunarFigures
#include "lincov/circumlunar/circumlunar_geometry.h"
#include "lincov/circumlunar/circumlunar_monte_carlo.h"
#include "lincov/scenario/scenario.h"
#include "reports/table.h"

namespace lincov {

struct CircumlunarProcedureResult {
  CircumlunarLinear linear;
  std::optional<CircumlunarMonteCarlo> mc;  ///< absent when monte_carlo.samples is 0
};

/// The point-3 rule on each side of its threshold (linear theory) and as flown (Monte Carlo).
struct RuleSides {
  double threshold_mph{0.0};
  /// P(|dv_3| < threshold) for dv_3 ~ N(dv_nom, C_3) of the position law at point 3 (sampled,
  /// 100 000 deterministic draws: standard error < 0.002).
  double p_position_linear{0.0};
  std::optional<double> p_position_mc;
  std::array<double, kCircumlunarPoints> rms_position_side{};  ///< procedure 4's linear RMS
  std::array<double, kCircumlunarPoints> rms_perilune_side{};  ///< procedure 3's linear RMS
  /// sqrt(p ms_position + (1 - p) ms_perilune): the mixture. At point 3 ms_position is the
  /// Gaussian's mean square below the threshold (exact); at points 4-6 it is unconditional,
  /// which ignores that the branch taken correlates with the deviations (an approximation,
  /// labelled so in the report).
  std::array<double, kCircumlunarPoints> rms_mixture{};
};

struct CircumlunarResults {
  InitialCovariances ic;
  std::vector<Sighting> plan;
  int moon_sightings{0};
  std::vector<CircumlunarProcedureResult> procedures;  ///< in the config's order
  std::optional<RuleSides> rule;
  TimeCoefficientStudy time_coefficient;
  /// Angle from r0 to the nominal site direction r_L0 in the sense of motion at points 4-6, rad
  /// (perigee guidance's plane is that of r0 and r_L: ill-conditioned near 180 deg).
  std::array<double, 3> psi_rad{};
  /// The geometry study (absent when report.geometry_points is 0).
  std::optional<CircumlunarGeometryStudy> geometry;
};

/// Runs everything the config asks for; the Monte Carlo on context.threads workers (the results
/// do not depend on it), reporting to context.progress / context.progress_bar. context.cancel
/// is checked between stages and before each Monte Carlo sample.
/// @throws Interrupted, std::runtime_error, NumericalError.
CircumlunarResults RunCircumlunar(const CircumlunarScenario& s, const RunContext& context);

nlohmann::json CircumlunarResultsJson(const CircumlunarScenario& s, const CircumlunarResults& r);
std::vector<reports::Table> CircumlunarTables(const CircumlunarScenario& s,
                                              const CircumlunarResults& r);
/// The report's scenario section: the geometry given, the choice of the default, the flags.
std::vector<std::string> CircumlunarScenarioParagraphs(const CircumlunarScenario& s,
                                                       const CircumlunarResults& r);

}  // namespace lincov
