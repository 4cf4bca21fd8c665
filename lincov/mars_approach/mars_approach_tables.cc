#include "lincov/mars_approach/mars_approach_tables.h"

#include <fmt/format.h>

#include <cmath>

#include "lincov/mars_approach/mars_approach_dispersion.h"
#include "lincov/mars_approach/mars_approach_fits.h"
#include "lincov/sampling/parallel_for.h"
#include "models/approach_guidance.h"

namespace lincov::mars {
namespace c = constants;
namespace {

using models::ApproachDeltaVEq3;
using models::DeviationDirection;

/// Step of the eq. (3) central difference dDeltaV/dr_p, km: Delta V is linear in r_p to
/// ~1e-4 relative over +/- 1 km (seed: "ΔV is linearly related to periapsis radius").
constexpr double kRpStepKm = 1.0;
/// The delta_n sweep for plane control covers 90 +/- this, deg.
constexpr double kPlaneDeltaHalfWidthDeg = 45.0;

AllowableRange FindRange(const std::vector<DirectionSweepPoint>& pts, bool theta_axis,
                         double factor) {
  AllowableRange r;
  std::size_t best = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (pts[i].total_mc_km < pts[best].total_mc_km) best = i;
  }
  auto axis = [&](std::size_t i) { return theta_axis ? pts[i].theta_n_deg : pts[i].delta_n_deg; };
  const double limit = factor * pts[best].total_mc_km;
  std::size_t lo = best, hi = best;
  while (lo > 0 && pts[lo - 1].total_mc_km <= limit) --lo;
  while (hi + 1 < pts.size() && pts[hi + 1].total_mc_km <= limit) ++hi;
  r.lo_deg = axis(lo);
  r.hi_deg = axis(hi);
  r.best_deg = axis(best);
  r.best_error = pts[best].total_mc_km;
  return r;
}

/// The measurement geometry of Table I at one T_p (both patterns share it).
struct Table1Geometry {
  double t_p_days;
  std::size_t j;     ///< evaluation index
  Vector6d xn;       ///< nominal state
  double r;          ///< nominal range, km
  Vector3d l;        ///< D direction (theta_n from the line of sight)
  Vector3d l_v;      ///< the comparison direction perpendicular to V
  double theta_v;    ///< theta of l_v, rad
  double sigma_r;    ///< subtended-angle range sigma, km
  double sigma_d;    ///< eq. (5), km
  double dv_per_km;  ///< |dDeltaV/dr_p|, km/s per km
};

Table1Geometry MakeTable1Geometry(const ApproachSetup& s, double tp) {
  const MarsApproachConfig& cfg = s.cfg;
  Table1Geometry g;
  g.t_p_days = tp;
  g.j = s.EvalIndex(tp);
  g.xn = s.NominalAt(tp * kDay);
  const Vector6d& xn = g.xn;
  g.r = xn.head<3>().norm();
  const double theta_n = cfg.theta_n_deg * c::kDegToRad;
  // The direction of D is built at the measurement time from the nominal line of sight and
  // orbit plane there, theta_n from the line of sight to Mars. The seed settles this: "The
  // results in table I apply to a deviation direction taken perpendicular to the nominal
  // range vector (theta_n = 90 deg)" (Approach-guidance accuracy), with figure 7's "the
  // deviation lies in the nominal orbital plane and is perpendicular to the nominal radius
  // vector" and Table II's 89.5-90.5 deg for pattern A.
  //
  // Why dr_p/dD is 0.23, not the seed's 0.93, for pattern A at T_p = 0.5 day (seed Table I:
  // 6.2 km = 0.93 x r sigma_theta, r = 137 700 km). A single angle at a fixed time cannot tell
  // an along-track (timing) error s from a cross-track one: D = l . dr picks up s (l . V_hat) =
  // s cos(gamma) for l perpendicular to r (gamma the flight-path angle; cos(gamma) = h / (r V)
  // = 0.056 at 0.5 day, 0.014 at 2.2 days). Pattern A's 2 m/s along V over 9.5 days gives
  // sigma_s = 1680 km, i.e. 94 km in D, against the 51 km cross-track part that carries r_p
  // (1.8 deg of 2 m/s); the regression slope is about 0.91 x 51^2 / (51^2 + 94^2) = 0.21 (0.234
  // from W with the correlations), and the Monte Carlo with the full dynamics agrees (0.234). A
  // slope >= 0.84 (6.2 km - 10 %) would need sigma_s cos(gamma) <= 0.3 x 51 km, i.e. an along-V
  // error <= 0.32 m/s, or a cross-track dispersion 6x ours (uncorrected sigma r_p ~ 290 km),
  // against the seed's "2 m/sec", "1.8 deg" and "Uncorrected values of dr_p in figures 9 and 10
  // are less than 200 km". A direction perpendicular to V instead (theta = 90 + 3.2 deg at 0.5
  // day) does give 0.91, the seed's value, but needs the range in D = r_n cos(theta_n) - r_a
  // cos(theta_a): eq. (5) with the subtended-angle sigma_r (339 km at 0.5 day) makes sigma_D 20
  // km (the seed's own "theta_n = 85 deg ... 28 km" example uses the same eq. (5) and slope
  // 0.93); the along-track ambiguity comes back through the range. At 2.2 days, where cos(gamma)
  // is 4x smaller, our 0.95 and 26.3 km match the seed's 0.93 and 26.0 km. So the seed's 6.2 km
  // does not follow from a consistent reading; we keep theta_n measured from the line of sight
  // and report the perpendicular-to-V direction beside it (Table I ingredients).
  g.l = DeviationDirection(xn, theta_n, cfg.delta_n_deg * c::kDegToRad);
  // The comparison direction: perpendicular to the nominal V in the plane of V and t_hat,
  // tilted delta_n out of the orbit plane like l.
  const Vector3d h_hat = xn.head<3>().cross(xn.tail<3>()).normalized();
  Vector3d n_v = xn.tail<3>().normalized().cross(h_hat);
  if (n_v.dot(DeviationDirection(xn, c::kPi / 2, 0.0)) < 0.0) n_v = -n_v;
  const double delta_n = cfg.delta_n_deg * c::kDegToRad;
  g.l_v = std::cos(delta_n) * n_v + std::sin(delta_n) * h_hat;
  g.theta_v = models::StarToBodyAngle(g.l_v, xn.head<3>());
  g.sigma_r =
      models::SigmaRangeSubtended(g.r, cfg.mars_radius_km, cfg.sigma_radius_km, s.sigma_alpha);
  g.sigma_d = models::SigmaDeviation(theta_n, g.r, g.sigma_r, s.sigma_theta);
  g.dv_per_km = DvPerKm(xn, s.lambda, s.nom.rp_km, s.mu);
  return g;
}

/// Table I's entries for pattern index pi at the geometry g.
Table1Row MakeTable1Row(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                        const Table1Geometry& g, int pi) {
  const Vector6d& xn = g.xn;
  const Matrix6d w = LinearW(s, pi, g.t_p_days * kDay);
  const Stats st = FitStats(s, mc, pi, g.j, xn, w, g.l, false);
  Table1Row row;
  row.t_p_days = g.t_p_days;
  row.pattern = kPatterns[pi];
  row.r_km = g.r;
  row.sigma_d_km = g.sigma_d;
  row.slope = st.lin.slope;
  row.slope_mc = st.slope_mc;
  row.measurement_km = std::abs(st.lin.slope) * g.sigma_d;
  {
    Vector6d a_v = Vector6d::Zero();
    a_v.head<3>() = g.l_v;
    const ConditionalFit fv = ConditionalLinearFit(a_v, PeriapsisRadiusGradient(xn, s.mu), w);
    row.theta_perp_v_deg = g.theta_v * c::kRadToDeg;
    row.slope_perp_v = fv.slope;
    row.scatter_perp_v_km = fv.scatter;
    row.measurement_perp_v_km =
        std::abs(fv.slope) * models::SigmaDeviation(g.theta_v, g.r, g.sigma_r, s.sigma_theta);
  }
  row.scatter_km = st.lin.scatter;
  row.scatter_mc_km = st.scatter_mc;
  row.scatter_mc_quadratic_km = st.scatter_mc_quadratic;
  row.cutoff_km = s.sigma_c / g.dv_per_km;
  row.total_km = std::sqrt(row.measurement_km * row.measurement_km +
                           row.scatter_km * row.scatter_km + row.cutoff_km * row.cutoff_km);
  row.total_mc_km =
      std::sqrt(row.measurement_km * row.measurement_km + row.scatter_mc_km * row.scatter_mc_km +
                row.cutoff_km * row.cutoff_km);
  row.sigma_rp_uncorrected_km = st.lin.sigma_y;
  const Vector3d r_hat = xn.head<3>().normalized();
  row.sigma_r_along_km = std::sqrt(r_hat.dot(w.topLeftCorner<3, 3>() * r_hat));
  row.dv_per_km_mps = g.dv_per_km * kMpsPerKms;
  double ss = 0;
  for (int k = 0; k < s.cfg.samples; ++k) {
    const double dv = ApproachDeltaVEq3(mc[pi][k][g.j], s.lambda, s.nom.rp_km, s.mu).lesser;
    ss += dv * dv;
  }
  row.dv_rms_mps = std::sqrt(ss / s.cfg.samples) * kMpsPerKms;
  return row;
}

/// One sweep point: D at (th_deg, de_deg), statistics of r_p (or the inclination, deg units).
DirectionSweepPoint SweepPoint(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                               const SweepGeometry& g, double th_deg, double de_deg, bool incl) {
  const double th = th_deg * c::kDegToRad;
  const Vector3d l = DeviationDirection(g.xs, th, de_deg * c::kDegToRad);
  const Stats st = FitStats(s, mc, g.pi, g.js, g.xs, g.w, l, incl);
  const double unit = incl ? c::kRadToDeg : 1.0;
  DirectionSweepPoint p;
  p.theta_n_deg = th_deg;
  p.delta_n_deg = de_deg;
  p.slope = st.lin.slope * unit;
  p.scatter_km = st.lin.scatter * unit;
  p.scatter_mc_km = st.scatter_mc * unit;
  const double meas = std::abs(st.lin.slope) * unit * g.rs * std::sin(th) * s.sigma_theta;
  p.total_km = std::hypot(meas, p.scatter_km);
  p.total_mc_km = std::hypot(meas, p.scatter_mc_km);
  return p;
}

}  // namespace

double DvPerKm(const Vector6d& x, double lambda, double rp, double mu) {
  const double plus = ApproachDeltaVEq3(x, lambda, rp + kRpStepKm, mu).lesser;
  const double minus = ApproachDeltaVEq3(x, lambda, rp - kRpStepKm, mu).lesser;
  return std::abs(plus - minus) / (2.0 * kRpStepKm);  // km/s per km
}

/// Table I: per T_p of guidance.t_p_days, pattern A then B.
std::vector<Table1Row> MakeTable1(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                                  const RunContext& context) {
  std::vector<Table1Row> rows;
  for (double tp : s.cfg.t_p_days) {
    CheckCancel(context.cancel);
    const Table1Geometry g = MakeTable1Geometry(s, tp);
    for (int pi = 0; pi < 2; ++pi) rows.push_back(MakeTable1Row(s, mc, g, pi));
  }
  return rows;
}

SweepGeometry MakeSweepGeometry(const ApproachSetup& s, int pi) {
  SweepGeometry g;
  g.pi = pi;
  g.js = s.EvalIndex(s.cfg.sweep_t_p_days);
  g.xs = s.NominalAt(s.cfg.sweep_t_p_days * kDay);
  g.rs = g.xs.head<3>().norm();
  g.w = LinearW(s, pi, s.cfg.sweep_t_p_days * kDay);
  return g;
}

PatternSweeps MakePatternSweeps(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                                const SweepGeometry& g, const RunContext& context) {
  const MarsApproachConfig& cfg = s.cfg;
  PatternSweeps sw;
  sw.pattern = kPatterns[g.pi];
  const double hw = cfg.theta_sweep_half_width_deg, ts = cfg.theta_sweep_step_deg;
  const int nt = static_cast<int>(std::round(2 * hw / ts));
  const double ds = cfg.delta_sweep_step_deg;
  const int nd = static_cast<int>(std::round(180.0 / ds));
  const int np = static_cast<int>(std::round(2 * kPlaneDeltaHalfWidthDeg / ds));
  StageProgress progress(context,
                         fmt::format("Mars approach sweeps, pattern {}", PatternName(sw.pattern)),
                         2 * (nt + 1) + nd + 1 + np + 1);
  sw.rp_theta.resize(nt + 1);
  sw.i_theta.resize(nt + 1);
  ParallelFor(nt + 1, context.threads, [&](int i) {
    CheckCancel(context.cancel);
    const double th = 90.0 - hw + i * ts;
    sw.rp_theta[i] = SweepPoint(s, mc, g, th, 0.0, false);
    sw.i_theta[i] = SweepPoint(s, mc, g, th, 90.0, true);
    progress.Tick();
    progress.Tick();
  });
  sw.rp_theta_range = FindRange(sw.rp_theta, true, cfg.allowable_factor);
  sw.i_theta_range = FindRange(sw.i_theta, true, cfg.allowable_factor);
  // delta_n sweeps at the best theta_n of the theta_n sweep.
  sw.rp_delta.resize(nd + 1);
  sw.i_delta.resize(np + 1);
  ParallelFor(nd + 1 + np + 1, context.threads, [&](int i) {
    CheckCancel(context.cancel);
    if (i <= nd) {
      sw.rp_delta[i] = SweepPoint(s, mc, g, sw.rp_theta_range.best_deg, -90.0 + i * ds, false);
    } else {
      const int m = i - (nd + 1);
      sw.i_delta[m] = SweepPoint(s, mc, g, sw.i_theta_range.best_deg,
                                 90.0 - kPlaneDeltaHalfWidthDeg + m * ds, true);
    }
    progress.Tick();
  });
  sw.rp_delta_range = FindRange(sw.rp_delta, false, cfg.allowable_factor);
  sw.i_delta_range = FindRange(sw.i_delta, false, cfg.allowable_factor);
  return sw;
}

/// Plane control (appendix) at the sweep time, theta_n = delta_n = 90 deg.
PlaneControl MakePlaneControl(const ApproachSetup& s, const ApproachMonteCarlo& mc,
                              const SweepGeometry& g) {
  const MarsApproachConfig& cfg = s.cfg;
  const Vector6d& xs = g.xs;
  const double sigma_d_s = g.rs * s.sigma_theta;  // eq. (7); range taken as nominal (see notes)
  PlaneControl pc;
  pc.pattern = kPatterns[g.pi];
  const Vector3d l_plane = DeviationDirection(xs, c::kPi / 2, c::kPi / 2);
  const Stats si = FitStats(s, mc, g.pi, g.js, xs, g.w, l_plane, true);
  pc.di_dD_deg_per_km = si.lin.slope * c::kRadToDeg;
  pc.scatter_i_deg = si.lin.scatter * c::kRadToDeg;
  pc.scatter_i_mc_deg = si.scatter_mc * c::kRadToDeg;
  pc.sigma_i_deg = std::hypot(pc.scatter_i_mc_deg, pc.di_dD_deg_per_km * sigma_d_s);
  pc.sigma_i_uncorrected_deg = si.lin.sigma_y * c::kRadToDeg;
  const Vector6d x_soi = s.nom.StateBefore(cfg.t_soi_days * kDay);
  const double xi_inf = std::asin(x_soi.tail<3>().normalized().z());
  pc.node_per_inclination_formula =
      models::NodeShiftPerInclination(models::Inclination(xs), xi_inf);
  // Regression of the node change on the inclination change, and the plane-change Delta V.
  double sii = 0, sni = 0, mi = 0, mn = 0, ssdv = 0;
  std::vector<double> di(cfg.samples), dn(cfg.samples);
  const Vector3d h_n = xs.head<3>().cross(xs.tail<3>()).normalized();
  for (int k = 0; k < cfg.samples; ++k) {
    const Vector6d& xa = mc[g.pi][k][g.js];
    di[k] = models::Inclination(xa) - models::Inclination(xs);
    dn[k] = std::remainder(models::NodeLongitude(xa) - models::NodeLongitude(xs), 2 * c::kPi);
    mi += di[k];
    mn += dn[k];
    const Vector3d h_a = xa.head<3>().cross(xa.tail<3>()).normalized();
    const double phi = std::atan2(h_a.cross(h_n).norm(), h_a.dot(h_n));
    const double dv = models::PlaneChangeDeltaV(xa.tail<3>().norm(), phi).dv;
    ssdv += dv * dv;
  }
  mi /= cfg.samples;
  mn /= cfg.samples;
  for (int k = 0; k < cfg.samples; ++k) {
    sii += (di[k] - mi) * (di[k] - mi);
    sni += (dn[k] - mn) * (di[k] - mi);
  }
  pc.node_per_inclination_regression = sni / sii;
  pc.dv_pc_rms_mps = std::sqrt(ssdv / cfg.samples) * kMpsPerKms;
  return pc;
}

}  // namespace lincov::mars
