#pragma once
// The Mars approach analysis of seed 003 (Hamer & Johnson 1972): the nominal approach hyperbola
// (V_inf derived from r_p and the time from the sphere of influence), oriented by a real
// 1971 Earth-Mars transfer (Lambert, eraPlan94/eraEpv00) or explicitly; the final-midcourse
// dispersion covariance W at each T_p for the error patterns A (along V) and B (normal to V);
// Table I (measurement, scatter, cut-off, total; linear and Monte Carlo), the Table II direction
// sweeps, plane-orientation control (appendix), and the midcourse range determination of
// eqs. (1)-(2) from the transfer's own geometry. Dynamics: Mars two-body, or with the Sun as a
// third body (dynamics.sun_third_body, models/mars_dynamics.h).
//
// Frames: Mars-centred, GCRS axes (J2000 mean equator); heliocentric states on the same axes.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "lincov/mars_approach/mars_approach_config.h"
#include "lincov/scenario/report_writer.h"
#include "lincov/scenario/scenario.h"
#include "models/types.h"
#include "reports/figure.h"
#include "reports/table.h"

namespace lincov {

/// Which way the final midcourse errors point (seed 003, "Effect of different midcourse
/// procedure").
enum class MidcoursePattern {
  kAlongV,   ///< "A": error essentially along V
  kNormalV,  ///< "B": error essentially perpendicular to V (in the orbit plane)
};
const char* PatternName(MidcoursePattern p);  ///< "A" | "B"

/// The nominal approach.
struct MarsApproachNominal {
  double mu{0.0};           ///< km^3/s^2 (constants::kGmMars)
  double rp_km{0.0};        ///< nominal periapsis radius
  double v_inf_kms{0.0};    ///< derived: T(r_soi -> periapsis) = t_soi
  double t_periapsis{0.0};  ///< TDB s past J2000
  Vector6d x_periapsis;     ///< 6x1, km, km/s, Mars-centred GCRS axes
  Vector3d asymptote_hat;   ///< unit incoming V_inf direction
  Vector3d sun_hat;         ///< unit direction Mars -> Sun at periapsis time
  double sun_out_of_plane_rad{0.0};
  // Transfer (orientation source "transfer"); zero otherwise.
  double t_departure{0.0};
  double v_inf_departure_kms{0.0};
  double v_inf_arrival_lambert_kms{0.0};  ///< |v2 - v_Mars| of the Lambert arc (not used: V_inf
                                          ///< comes from the seed's r_p and t_soi)
  Vector3d v1_helio{Vector3d::Zero()};    ///< heliocentric velocity after departure, km/s
  Vector3d v_inf_departure_hat{Vector3d::Zero()};

  /// The nominal state t_before seconds before periapsis (two-body, exact).
  Vector6d StateBefore(double t_before_s) const;
};

/// Builds the nominal approach from the config.
/// @throws std::invalid_argument if the Sun angle cannot be met with the asymptote (the Sun
/// would have to be more than sun_out_of_plane from the asymptote direction).
MarsApproachNominal BuildMarsApproachNominal(const MarsApproachConfig& config);

/// Covariance (3x3, km^2/s^2) of the final midcourse velocity error e u(eps_in, eps_out) for
/// e ~ N(0, sigma_dv), pointing angles eps ~ N(0, sigma) about the pattern's direction (V for A,
/// the in-plane normal V x h for B), exact second moments (E[cos^2 eps] = (1 + exp(-2 s^2))/2).
Matrix3d MidcourseVelocityCovariance(const Vector6d& x_midcourse, MidcoursePattern pattern,
                                     double sigma_dv_kms, double sigma_in_rad,
                                     double sigma_out_rad);

/// W at t_before_s before periapsis (6x6, km, km/s, Mars-centred GCRS axes): the final
/// midcourse velocity covariance (above) at midcourse.days_before_periapsis carried by the STM of
/// the config's dynamics (Mars two-body, or with the Sun: dynamics.sun_third_body),
/// W = Phi W0 Phi^T, W0 = diag(0, W_v), Phi from transition::Propagator's variational equations.
Matrix6d FinalMidcourseDispersion(const MarsApproachNominal& nominal,
                                  const MarsApproachConfig& config, MidcoursePattern pattern,
                                  double t_before_s);

/// Gradient of the periapsis radius of the osculating conic w.r.t. the state (6x1: km/km,
/// km/(km/s)), exact (ceres::Jet).
Vector6d PeriapsisRadiusGradient(const Vector6d& x, double mu);

/// Linear-Gaussian statistics of y = g.dx given D = a.dx for dx ~ (0, W): slope Cov(y, D) /
/// Var(D), scatter sqrt(Var(y) - Cov^2 / Var(D)) (the conditional sigma of y given D), sigma_y.
struct ConditionalFit {
  double slope{0.0};
  double scatter{0.0};
  double sigma_y{0.0};
};
ConditionalFit ConditionalLinearFit(const Vector6d& a, const Vector6d& g, const Matrix6d& w);

/// Least-squares line y = c0 + k d through the points (d[i], y[i]): {k, residual sigma with
/// n - 2 degrees of freedom} (units of y per unit of d, units of y).
std::pair<double, double> FitLine(const std::vector<double>& d, const std::vector<double>& y);

/// One Table I column entry.
struct Table1Row {
  double t_p_days{0.0};
  MidcoursePattern pattern{MidcoursePattern::kAlongV};
  double r_km{0.0};                     ///< nominal range at T_p
  double sigma_d_km{0.0};               ///< eq. (5)
  double slope{0.0};                    ///< dr_p/dD, linear (Cov(r_p, D) / Var(D) from W)
  double slope_mc{0.0};                 ///< the fitted line's slope through the Monte Carlo points
  double measurement_km{0.0};           ///< |slope| sigma_D (eq. (6))
  double scatter_km{0.0};               ///< linear: conditional sigma of dr_p given D from W
  double scatter_mc_km{0.0};            ///< residual sigma about the fitted line (full dynamics)
  double scatter_mc_quadratic_km{0.0};  ///< residual sigma about a fitted parabola in D
  double cutoff_km{0.0};                ///< sigma_c / |dDeltaV/dr_p| (eq. (3), lambda)
  double total_km{0.0};                 ///< RSS of measurement, scatter, cut-off (linear)
  double total_mc_km{0.0};              ///< the same with the Monte Carlo scatter
  double sigma_rp_uncorrected_km{0.0};  ///< sqrt(Var(r_p)) before guidance
  double sigma_r_along_km{0.0};         ///< 1 sigma of the range deviation dr at T_p
  double dv_per_km_mps{0.0};            ///< |dDeltaV/dr_p|, m/s per km (Fig. 6)
  double dv_rms_mps{0.0};               ///< RMS eq. (3) Delta V over the samples, m/s
  // The same with D perpendicular to the nominal V instead of r (a diagnostic of the seed's
  // dr_p/dD ~ 0.93; see the comment in RunMarsApproach): theta of that direction, linear slope
  // and scatter, and the measurement row from eq. (5) at that theta (range now needed).
  double theta_perp_v_deg{0.0};
  double slope_perp_v{0.0};
  double scatter_perp_v_km{0.0};
  double measurement_perp_v_km{0.0};
};

/// One point of a direction sweep.
struct DirectionSweepPoint {
  double theta_n_deg{0.0};
  double delta_n_deg{0.0};
  double slope{0.0};
  double scatter_km{0.0};
  double scatter_mc_km{0.0};
  double total_km{0.0};     ///< RSS(|slope| r sin(theta) sigma_theta, scatter) (range nominal)
  double total_mc_km{0.0};  ///< the same with the Monte Carlo scatter
};

struct AllowableRange {
  double lo_deg{0.0};
  double hi_deg{0.0};
  double best_deg{0.0};
  double best_error{0.0};  ///< km (r_p) or deg (plane)
};

/// Table II and the sweeps of one pattern.
struct PatternSweeps {
  MidcoursePattern pattern{MidcoursePattern::kAlongV};
  std::vector<DirectionSweepPoint> rp_theta;  ///< theta_n sweep at delta_n = 0 (periapsis radius)
  std::vector<DirectionSweepPoint> rp_delta;  ///< delta_n sweep at theta_n = 90
  std::vector<DirectionSweepPoint>
      i_theta;  ///< theta_n sweep at delta_n = 90 (inclination; deg units)
  std::vector<DirectionSweepPoint> i_delta;  ///< delta_n sweep about 90 at theta_n = 90
  AllowableRange rp_theta_range, rp_delta_range, i_theta_range, i_delta_range;  ///< from MC
};

/// Plane orientation control (appendix) at the sweep T_p, theta_n = delta_n = 90 deg.
struct PlaneControl {
  MidcoursePattern pattern{MidcoursePattern::kAlongV};
  double di_dD_deg_per_km{0.0};  ///< linear
  double scatter_i_deg{0.0};
  double scatter_i_mc_deg{0.0};
  double sigma_i_deg{0.0};  ///< RSS(scatter_mc, di/dD sigma_D)
  double sigma_i_uncorrected_deg{0.0};
  double node_per_inclination_formula{0.0};     ///< appendix formula (with tan xi, see header)
  double node_per_inclination_regression{0.0};  ///< Cov(dLambda_N, di) / Var(di), Monte Carlo
  double dv_pc_rms_mps{0.0};                    ///< RMS 2 V sin(phi/2), phi = plane tilt
};

/// Eqs. (1)-(2), Figure 3.
struct RangeDetermination {
  double r_e_km{0.0};   ///< vehicle-Earth range at days_from_earth
  double r_em_km{0.0};  ///< Earth-Moon distance then
  double b_moon_deg{0.0}, a_moon_deg{0.0}, c_moon_deg{0.0};
  double sigma_b_moon_km{0.0}, sigma_c_moon_km{0.0};  ///< eq. (1), eq. (2) at the actual B
  double a_sun_deg{0.0}, b_sun_deg{0.0}, c_sun_deg{0.0};
  double sigma_b_sun_km{0.0}, sigma_c_sun_km{0.0};
  std::vector<double> curve_b_deg, curve_sigma_eq1_km, curve_sigma_eq2_km;  ///< Moon, vs B
};

/// Monte Carlo points at the sweep T_p (for the figures).
struct ScatterSample {
  double d_km;          ///< D at the config's (theta_n, delta_n), km (Figs. 9-11)
  double drp_km;        ///< r_p - nominal r_p, km
  double di_deg;        ///< inclination change, deg (Figs. 16-17)
  double d_plane_km;    ///< D at theta_n = delta_n = 90 deg, km
  double dv_eq3_mps;    ///< eq. (3) Delta V, lesser root, m/s
  double gamma_deg;     ///< flight-path angle of the perturbed trajectory, deg (Figs. 7-8)
  double d_perp_r_km;   ///< D in the nominal plane perpendicular to r_n (theta_n = 90, delta_n = 0)
  double d_rotated_km;  ///< D with that direction rotated kFig8RotationDeg in the plane (Fig. 8)
};

/// Fig. 8: the deviation direction of Fig. 7 rotated this much in the nominal orbital plane
/// (theta_n = 90 deg + this, delta_n = 0). The seed: "its direction has been changed 2 deg in the
/// nominal orbital plane"; it gives no sign, we increase theta_n.
inline constexpr double kFig8RotationDeg = 2.0;

/// Fig. 13: D (theta_n = 90 deg, delta_n = 0) and dr_p of every Monte Carlo trajectory at one
/// measurement time (one of guidance.t_p_days or sweep.t_p_days).
struct DeviationAtTime {
  double t_p_days{0.0};
  std::vector<double> d_km;    ///< one per sample
  std::vector<double> drp_km;  ///< one per sample
};

/// Fig. 18 (appendix): the plane change of the Monte Carlo trajectories at one time: RMS angle
/// phi between the perturbed and nominal orbit planes and RMS Delta V_pc = 2 V sin(phi/2).
struct PlaneChangeAtTime {
  double t_p_days{0.0};
  double rms_tilt_deg{0.0};
  double rms_dv_pc_mps{0.0};
};

struct MarsApproachResults {
  MarsApproachNominal nominal;
  std::vector<Table1Row> table1;
  std::vector<PatternSweeps> sweeps;
  std::vector<PlaneControl> plane;
  RangeDetermination range;
  std::vector<std::vector<ScatterSample>> samples;  ///< per pattern
  std::vector<double> fig6_t_days, fig6_dv_per_km_mps;
  /// Fig. 13: per pattern, per evaluation time (decreasing T_p).
  std::vector<std::vector<DeviationAtTime>> deviation_at_times;
  /// Fig. 18: per pattern, per evaluation time (decreasing T_p).
  std::vector<std::vector<PlaneChangeAtTime>> plane_change_at_times;
  /// Fig. 18 curves: Delta V_pc (m/s) on the nominal for plane changes fig18_phi_deg[i], at the
  /// times fig6_t_days: fig18_dv_pc_mps[i][k].
  std::vector<double> fig18_phi_deg;
  std::vector<std::vector<double>> fig18_dv_pc_mps;
};

/// Runs the whole analysis (Monte Carlo with config.samples, config.seed; deterministic). Sample
/// k of pattern p (0 = A, 1 = B) draws from its own stream SampleStream(seed, k, p)
/// (lincov/sampling/sample_stream.h: the same numbers on every standard library) three standard
/// normal values in this order: the Delta V magnitude error, the in-plane and the out-of-plane
/// pointing errors (so a sample depends neither on the number of samples nor on the threads,
/// and tests can redraw it).
/// The Monte Carlo samples and the sweep points run `context.threads` at a time (results do not
/// depend on it); context.cancel is checked before every sample and sweep point (throws
/// Interrupted); context.progress hears each stage.
MarsApproachResults RunMarsApproach(const MarsApproachConfig& config,
                                    const RunContext& context = {});

/// Eqs. (1)-(2) and Figure 3, days_from_earth after departure on the transfer's geocentric
/// escape hyperbola (orientation source "transfer").
RangeDetermination MakeRangeDetermination(const MarsApproachConfig& config,
                                          const MarsApproachNominal& nominal);

/// The final-midcourse velocity error (3x1, km/s) of sample k of pattern index p (the draws
/// above): magnitude N(0, dv_sigma) along the unit direction tilted from `along` towards
/// `across` by the in-plane pointing error and towards `normal` by the out-of-plane one. Used by
/// RunMarsApproach with the error frame of the approach, and by tests to redraw a sample.
Vector3d MidcourseErrorSample(const MarsApproachConfig& config, int p, int k, const Vector3d& along,
                              const Vector3d& across, const Vector3d& normal);

/// The report's figures (figures/NAME.svg): Figs. 3, 6, 7, 8, 9-12, 13, 16-17, 18 and the
/// Table II sweeps, from the results alone (no recomputation; deterministic).
std::vector<reports::Figure> MakeMarsApproachFigures(const MarsApproachConfig& config,
                                                     const MarsApproachResults& results);

/// The report's tables (what `lincov run` prints, and tables.md/csv/tex): the nominal approach,
/// Table I, its ingredients, Table II, plane control, range determination (transfer only).
std::vector<reports::Table> MarsApproachTables(const MarsApproachConfig& config,
                                               const MarsApproachResults& results);

/// The results.json document: "kind" and "scenario" ("mars_approach"), "name", the nominal's
/// v_inf_kms, rp_km, sun_out_of_plane_deg, "table1", "table2", "plane", "range_determination".
nlohmann::json MarsApproachResultsJson(const MarsApproachConfig& config,
                                       const MarsApproachResults& results);

/// Everything of the report directory in memory: tables, figures, results.json, index.html
/// (figures optional: a machine without gnuplot gets the rest and a warning).
ScenarioReport MarsApproachReport(const MarsApproachConfig& config,
                                  const MarsApproachResults& results,
                                  const ReportFormats& formats = {});

}  // namespace lincov
