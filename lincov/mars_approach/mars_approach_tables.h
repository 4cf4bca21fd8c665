#pragma once
// The tables of the Mars approach (seed 003): Table I (measurement, scatter, cut-off and total
// error of the periapsis radius at each T_p, linear and Monte Carlo), the Table II direction
// sweeps with their allowable ranges, and plane-orientation control (appendix).
#include <vector>

#include "lincov/mars_approach/mars_approach_monte_carlo.h"
#include "lincov/mars_approach/mars_approach_reference.h"
#include "lincov/scenario/scenario.h"
#include "models/types.h"

namespace lincov {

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

namespace mars {

/// |dDeltaV/dr_p| of eq. (3) (km/s per km) at x for the guidance angle lambda (rad), by a central
/// difference in the target r_p (km) of +/- 1 km.
double DvPerKm(const Vector6d& x, double lambda, double rp, double mu);

/// Table I: per T_p of guidance.t_p_days, pattern A then B. Checks context.cancel per T_p.
std::vector<Table1Row> MakeTable1(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                                  const RunContext& context);

/// The sweep time's nominal, its W and the sample index there.
struct SweepGeometry {
  int pi;
  std::size_t js;  ///< evaluation index of sweep.t_p_days
  Vector6d xs;     ///< nominal state
  double rs;       ///< nominal range, km
  Matrix6d w;      ///< linear W (6x6, km, km/s)
};

SweepGeometry MakeSweepGeometry(const ApproachSetup& s, int pi);

/// Table II's sweeps of one pattern; the points `context.threads` at a time, each into its own
/// slot (so the result does not depend on the threads).
PatternSweeps MakePatternSweeps(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                                const SweepGeometry& g, const RunContext& context);

/// Plane control (appendix) at the sweep time, theta_n = delta_n = 90 deg.
PlaneControl MakePlaneControl(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                              const SweepGeometry& g);

}  // namespace mars
}  // namespace lincov
