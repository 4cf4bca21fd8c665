#include "lincov/circumlunar/circumlunar_geometry.h"

#include <algorithm>
#include <cmath>
#include <regex>
#include <stdexcept>

#include "lincov/circumlunar/circumlunar_analysis.h"
#include "lincov/sampling/parallel_for.h"
#include "lincov/sampling/statistics.h"
#include "lincov/scenario/report_writer.h"  // CheckCancel, Interrupted
#include "models/constants.h"
#include "models/time_scales.h"
#include "transition/return_geometry.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
// The procedure whose corrections 4-6 the study follows (improved perigee guidance, sec. 7).
constexpr char kStudyProcedure[] = "3";
// Perigee guidance's points: 4, 5, 6 (0-based 3, 4, 5).
constexpr int kFirstPerigeePoint = 3;

double AngleAboutMotion(const Vector3d& a, const Vector3d& b, const Vector3d& n) {
  double x = std::atan2(a.cross(b).dot(n.normalized()), a.dot(b));
  if (x < 0.0) x += 2.0 * c::kPi;
  return x;
}

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

CircumlunarGeometryPoint StudyOne(const CircumlunarScenario& s, double alpha0_rad, int mc_samples) {
  CircumlunarGeometryPoint p;
  p.alpha0_rad = alpha0_rad;
  CircumlunarConfig cfg = s.config;
  cfg.reference.landing_longitude_deg.reset();
  cfg.reference.perigee_to_site_angle_deg = alpha0_rad * c::kRadToDeg;
  CircumlunarScenario g;
  try {
    g = BuildCircumlunarScenario(cfg, &s);
  } catch (const std::exception& e) {  // unreachable or not converged: a row saying so
    p.failure = FirstLine(e.what());
    return p;
  }
  p.ok = true;
  p.landing_longitude_deg = g.reference.landing_longitude_rad * c::kRadToDeg;
  p.tli_utc = models::TdbSecondsToIso(g.reference.tli_time);
  p.angle_rad = PerigeeGuidanceAngles(g);
  const InitialCovariances ic = CircumlunarInitialCovariances(g);
  const std::vector<Sighting> plan = PlanSightings(g, ic);
  const CircumlunarLinear lin = AnalyseCircumlunarLinear(g, kStudyProcedure, ic, plan);
  for (int i = 0; i < 3; ++i) p.linear_mph[i] = lin.rms_mph[kFirstPerigeePoint + i];
  if (mc_samples < 2) return p;
  std::array<std::vector<double>, 3> dv;
  for (int i = 0; i < mc_samples; ++i) {
    const CircumlunarSample r = FlyCircumlunarSample(
        g, kStudyProcedure, ic, plan, lin, cfg.monte_carlo.seed, static_cast<std::uint64_t>(i));
    if (!r.ok) {
      ++p.mc_failed;
      continue;
    }
    for (int k = 0; k < 3; ++k) dv[k].push_back(r.dv_mph[kFirstPerigeePoint + k]);
  }
  p.mc_samples = mc_samples;
  for (int k = 0; k < 3; ++k) {
    if (dv[k].size() < 2) continue;
    const RmsStatistic st = RmsStatistics(dv[k], kConfidence95);
    p.mc[k] = {st.rms, st.ci_lo, st.ci_hi, st.mean};
  }
  return p;
}

}  // namespace

const char* ConditioningFlagMeaning() {
  return "A flagged point has the vehicle within 20 deg of the anti-site direction (angle r0 -> "
         "r_L near 180 deg): the plane of perigee guidance, through r0 and r_L, is then "
         "ill-determined, so small errors tilt it a lot; corrections 4-6 and the inclination "
         "change grow and the Monte Carlo leaves the linear analysis.";
}

std::array<double, 3> PerigeeGuidanceAngles(const CircumlunarScenario& s) {
  const auto& ref = s.reference;
  std::array<double, 3> out{};
  for (int i = 0; i < 3; ++i) {
    const double t = s.point_times[kFirstPerigeePoint + i];
    const Vector6d x = s.dynamics.propagator->Propagate(ref.perilune_time, ref.perilune_state, t);
    out[i] = AngleAboutMotion(x.head<3>(), s.perigee_target.u_l0, x.head<3>().cross(x.tail<3>()));
  }
  return out;
}

bool ConditioningFlagged(double angle_rad) {
  return std::abs(angle_rad * c::kRadToDeg - 180.0) < kConditioningFlagDeg;
}

std::vector<Alpha0Band> BandsFromMessage(const std::string& message) {
  static const std::regex kRange(R"(between (-?[0-9.]+) and (-?[0-9.]+) rad \((\w+)\))");
  std::vector<Alpha0Band> out;
  for (auto it = std::sregex_iterator(message.begin(), message.end(), kRange);
       it != std::sregex_iterator(); ++it) {
    out.push_back({std::stod((*it)[1].str()), std::stod((*it)[2].str()), (*it)[3].str()});
  }
  return out;
}

std::vector<Alpha0Band> ReachableAlpha0Bands(const CircumlunarScenario& s) {
  const auto& ref = s.reference;
  const auto& eph = *s.dynamics.ephemeris;
  const double guess = s.spec.tli_epoch_guess_tdb;
  const transition::CarriedReturn carried =
      transition::CarryReturn(eph, ref.perilune_time, ref.entry_time, ref.entry_state,
                              (ref.tli_time - guess) / c::kSecondsPerHour);
  const transition::EpochWindow window{guess, s.spec.epoch_search_window_s / c::kSecondsPerHour,
                                       "TLI"};
  // alpha0 = phi - (entry -> perigee angle): the reference's own shift.
  const double shift = ref.entry_range_angle - ref.perigee_to_site_angle_rad;
  try {
    transition::ThrowUnreachable(carried, eph, s.dynamics.earth->Pole(), ref.site, window, "alpha0",
                                 ref.perigee_to_site_angle_rad, shift);
  } catch (const transition::UnreachableGeometry& e) {
    return BandsFromMessage(e.what());
  }
}

CircumlunarGeometryStudy StudyCircumlunarGeometry(const CircumlunarScenario& s, int points,
                                                  int mc_samples, const RunContext& context) {
  CircumlunarGeometryStudy study;
  study.latitude_deg = s.config.reference.landing_latitude_deg;
  const double alpha_ref = s.reference.perigee_to_site_angle_rad;
  const std::vector<Alpha0Band> bands = ReachableAlpha0Bands(s);
  const auto holds = [&](const Alpha0Band& b) {
    return alpha_ref >= b.lo_rad - 1e-3 && alpha_ref <= b.hi_rad + 1e-3;  // the message's 1e-3
  };
  const auto it = std::find_if(bands.begin(), bands.end(), holds);
  if (it == bands.end()) {
    throw std::runtime_error("geometry study: no reachable alpha0 band holds the reference's");
  }
  study.band = *it;
  // Midpoints of `points` equal cells: the band's ends are roots at the window's edge, which the
  // final 4x4 solve may move out of it.
  study.points.resize(static_cast<std::size_t>(points));
  ParallelFor(points, context.threads, [&](int i) {
    CheckCancel(context.cancel);
    const double a =
        study.band.lo_rad + (i + 0.5) * (study.band.hi_rad - study.band.lo_rad) / points;
    study.points[static_cast<std::size_t>(i)] = StudyOne(s, a, mc_samples);
  });
  return study;
}

}  // namespace lincov
