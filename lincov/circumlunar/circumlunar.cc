#include "lincov/circumlunar/circumlunar.h"

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <variant>

#include "lincov/circumlunar/circumlunar_geometry.h"
#include "lincov/scenario/results_json.h"
#include "models/constants.h"
#include "models/kepler.h"
#include "models/time_scales.h"
#include "reports/atomic_file.h"
#include "reports/table.h"
#include "transition/lambert.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
// km/s -> mph: 3600 s/h / 1.609344 km/mi.
constexpr double kMphPerKms = c::kSecondsPerHour / c::kKmPerStatuteMile;

double AngleAbout(const Vector3d& a, const Vector3d& b, const Vector3d& n) {
  double x = std::atan2(a.cross(b).dot(n.normalized()), a.dot(b));
  if (x < 0.0) x += 2.0 * c::kPi;
  return x;
}

std::string WindowText(const CircumlunarReferenceConfig& r) {
  return fmt::format("for TLI within \u00b1{:g} days of {} UTC", r.epoch_search_window_days,
                     r.epoch_utc);
}

// The transition layer's bands "between A and B rad (BRANCH)", in degrees.
std::string RangesInDegrees(const std::string& message) {
  std::string out;
  for (const Alpha0Band& b : BandsFromMessage(message)) {
    if (!out.empty()) out += " or ";
    out += fmt::format("between {:.1f} and {:.1f} deg ({})", b.lo_rad * c::kRadToDeg,
                       b.hi_rad * c::kRadToDeg, b.branch);
  }
  return out;
}

// The transition layer's UnreachableGeometry in the config's keys and units: one line, the
// reachable band for the window, what to change (exit status 2 upstream).
[[noreturn]] void ThrowUnreachableInConfigTerms(const transition::UnreachableGeometry& e,
                                                const CircumlunarConfig& config) {
  const CircumlunarReferenceConfig& r = config.reference;
  const std::string window = WindowText(r);
  const std::string widen = fmt::format(
      "move reference.epoch_utc or widen reference.epoch_search_window_days (now {:g}, at most "
      "14.8)",
      r.epoch_search_window_days);
  std::string message;
  if (std::isnan(e.angle_min_rad())) {
    message = fmt::format(
        "reference.landing_latitude_deg: expected a latitude within \u00b1{:.1f} deg (the return "
        "plane's reach {}), found {:g} deg; change reference.landing_latitude_deg, or {}",
        e.reachable_latitude_deg(), window, r.landing_latitude_deg, widen);
  } else if (r.perigee_to_site_angle_deg) {
    message = fmt::format(
        "reference.perigee_to_site_angle_deg: expected alpha0 {} at reference.landing_latitude_deg "
        "= {:g} ({}), found {:g} deg; change reference.perigee_to_site_angle_deg or "
        "reference.landing_latitude_deg, or {}",
        RangesInDegrees(e.what()), r.landing_latitude_deg, window, *r.perigee_to_site_angle_deg,
        widen);
  } else {
    message = fmt::format(
        "reference.landing_longitude_deg: the site ({:g} deg, {:g} deg) lies under no return "
        "plane with an entry range angle phi in (2.9, 85.9) deg (0.05 to 1.5 rad) {} (at "
        "latitude {:g} deg the plane crosses at phi {}); {}, or give "
        "reference.perigee_to_site_angle_deg instead of the longitude",
        r.landing_latitude_deg, r.landing_longitude_deg.value_or(0.0), window,
        r.landing_latitude_deg, RangesInDegrees(e.what()), widen);
  }
  throw transition::UnreachableGeometry(message, e.reachable_latitude_deg(), e.angle_min_rad(),
                                        e.angle_max_rad());
}

}  // namespace

CircumlunarScenario BuildCircumlunarScenario(const CircumlunarConfig& config,
                                             const CircumlunarScenario* like) {
  CircumlunarScenario s;
  s.config = config;
  const auto& r = config.reference;
  s.spec.tli_epoch_guess_tdb = models::UtcIsoToTdbSeconds(r.epoch_utc);
  s.spec.parking_radius_km = c::kRadiusEarth + r.parking_orbit_altitude_km;
  s.spec.perilune_radius_km = c::kRadiusMoon + r.perilune_altitude_km;
  s.spec.perigee_radius_km = c::kRadiusEarth + r.vacuum_perigee_altitude_km;
  // alpha0 given: the longitude is the targeting's unknown (its starting value is irrelevant:
  // the epoch search sets it).
  s.spec.site = models::LandingSite::FromGeodetic(
      r.landing_latitude_deg * c::kDegToRad, r.landing_longitude_deg.value_or(0.0) * c::kDegToRad);
  if (r.perigee_to_site_angle_deg) {
    s.spec.perigee_to_site_angle_rad =
        std::remainder(*r.perigee_to_site_angle_deg * c::kDegToRad, 2.0 * c::kPi);
  }
  s.spec.epoch_search_window_s = r.epoch_search_window_days * c::kSecondsPerDay;
  s.spec.tli_speed_guess_kms = r.tli_speed_guess_kms;
  s.spec.phi_guess_rad = r.entry_range_angle_guess_rad;
  transition::PropagatorOptions opt;
  opt.rel_tol = config.rel_tol;
  opt.abs_tol = config.abs_tol;
  const bool same_dynamics = like != nullptr && like->config.rel_tol == config.rel_tol &&
                             like->config.abs_tol == config.abs_tol;
  s.dynamics = transition::MakeCircumlunarDynamics(
      s.spec, opt, like != nullptr ? like->dynamics.ephemeris : nullptr);
  try {
    s.reference = transition::TargetCircumlunar(s.spec, s.dynamics,
                                                same_dynamics ? &like->reference.start : nullptr);
  } catch (const transition::UnreachableGeometry& e) {
    ThrowUnreachableInConfigTerms(e, config);
  }
  // With alpha0 given the spec's longitude was a placeholder: from here on the spec names the
  // site landed at (the solved longitude), as the reference does.
  s.spec.site = s.reference.site;
  const auto& ref = s.reference;
  const auto& p = config.points;
  s.point_times = {ref.tli_time + p.point1_after_tli_h * c::kSecondsPerHour,
                   ref.soi_entry_time,
                   ref.perilune_time - p.point3_before_perilune_h * c::kSecondsPerHour,
                   ref.soi_exit_time,
                   ref.soi_exit_time + p.point5_after_soi_exit_h * c::kSecondsPerHour,
                   ref.entry_time - p.point6_before_entry_h * c::kSecondsPerHour};

  const transition::Propagator* prop = s.dynamics.propagator.get();
  const models::EphemerisTable* eph = s.dynamics.ephemeris.get();
  s.guidance_dynamics.propagate = [prop](double t0, const Vector6d& x0, double t1) {
    return prop->Propagate(t0, x0, t1);
  };
  const auto find_event = [prop](double time_ulps) {
    return [prop, time_ulps](double t0, const Vector6d& x0, double t_max,
                             const std::function<double(double, const Vector6d&)>& g) {
      const std::optional<transition::EventState> e =
          prop->FindEventState(t0, x0, t_max, g, time_ulps);
      return e ? std::optional<models::TimedState>(models::TimedState{e->t, e->x}) : std::nullopt;
    };
  };
  s.guidance_dynamics.find_event = find_event(transition::kEventTimeUlps);
  s.guidance_dynamics.moon = [eph](double t) { return eph->State(models::Body::kMoon, t); };
  s.guidance_dynamics.lambert_v1 = [](const Vector3d& r1, const Vector3d& r2, double tof, double mu,
                                      const Vector3d& n) {
    return transition::SolveLambert(r1, r2, tof, mu, n).v1;
  };
  s.guidance_dynamics_exact = s.guidance_dynamics;
  s.guidance_dynamics_exact.find_event = find_event(0.0);

  const Vector6d s_p = transition::Selenocentric(*eph, ref.perilune_time, ref.perilune_state);
  s.perilune_radius_km = s_p.head<3>().norm();
  s.point2_target_gcrs = prop->Propagate(ref.tli_time, ref.tli_state, s.point_times[1]).head<3>();
  s.point4_target_mci =
      transition::Selenocentric(
          *eph, s.point_times[3],
          prop->Propagate(ref.perilune_time, ref.perilune_state, s.point_times[3]))
          .head<3>();
  auto& pt = s.perigee_target;
  pt.r_p = s.spec.perigee_radius_km;
  pt.t_p0 = ref.perigee_time;
  pt.u_l0 = ref.landing_site_unit_gcrs;
  const Vector3d h_p = ref.perigee_state.head<3>().cross(ref.perigee_state.tail<3>());
  pt.alpha0 = AngleAbout(ref.perigee_state.head<3>(), pt.u_l0, h_p);
  pt.pole = s.dynamics.earth->Pole();
  pt.earth_rate = c::kPi / 12.0 / c::kSecondsPerHour;  // the seed's pi/12 per hour
  pt.reentry_speed_ratio = config.guidance.reentry_speed_ratio;
  pt.time_coefficient = TimeCoefficientSiPerKm2(config.guidance);
  return s;
}

namespace {

Vector3d CorrectionOfLaw(const CircumlunarScenario& s, const std::string& id, int k, double t,
                         const Vector6d& x_hat, std::string* law, bool exact) {
  const auto& g = exact ? s.guidance_dynamics_exact : s.guidance_dynamics;
  auto set = [law](const char* name) {
    if (law != nullptr) *law = name;
  };
  switch (k) {
    case 0:
      set("position");
      return models::PositionGuidance(t, x_hat, s.point_times[1], s.point2_target_gcrs,
                                      models::CentralBody::kEarth, g);
    case 1:
      set("perilune");
      return models::PeriluneGuidance(t, x_hat, s.perilune_radius_km, s.reference.flyby_normal_mci,
                                      g);
    case 2: {
      if (id == "4" || id == "rule") {
        const Vector3d dv = models::PositionGuidance(
            t, x_hat, s.point_times[3], s.point4_target_mci, models::CentralBody::kMoon, g);
        if (id == "4" || dv.norm() * kMphPerKms < s.config.guidance.rule_threshold_mph) {
          set("position");
          return dv;
        }
      }
      set("perilune");
      return models::PeriluneGuidance(t, x_hat, s.perilune_radius_km, s.reference.flyby_normal_mci,
                                      g);
    }
    default: {
      const models::PerigeeVariant v = id == "1"   ? models::PerigeeVariant::kOriginal
                                       : id == "2" ? models::PerigeeVariant::kAdjustedTime
                                                   : models::PerigeeVariant::kImproved;
      set(id == "1" ? "perigee" : id == "2" ? "perigee (adjusted time)" : "improved perigee");
      return models::PerigeeGuidance(t, x_hat, s.perigee_target, v, g);
    }
  }
}

}  // namespace

Vector3d CircumlunarCorrection(const CircumlunarScenario& s, const std::string& id, int k, double t,
                               const Vector6d& x_hat, std::string* law, bool exact) {
  std::string name;
  const Vector3d dv = CorrectionOfLaw(s, id, k, t, x_hat, &name, exact);
  if (law != nullptr) *law = name;
  if (!dv.allFinite()) {
    throw std::runtime_error(fmt::format(
        "{} guidance at point {} gave a non-finite correction: its conic is undefined for this "
        "estimate",
        name, k + 1));
  }
  return dv;
}

PerfectRun RunPerfect(const CircumlunarScenario& s, const std::string& id) {
  PerfectRun run;
  run.id = id;
  double t = s.reference.tli_time;
  Vector6d x = s.reference.tli_state;
  for (int k = 0; k < kCircumlunarPoints; ++k) {
    x = s.dynamics.propagator->Propagate(t, x, s.point_times[k]);
    t = s.point_times[k];
    run.dv[k] = CircumlunarCorrection(s, id, k, t, x, &run.law[k], /*exact=*/true);
    x.tail<3>() += run.dv[k];
    run.state_after[k] = x;
  }
  return run;
}

TimeCoefficientStudy StudyTimeCoefficient(const CircumlunarScenario& s) {
  TimeCoefficientStudy out;
  const auto& ref = s.reference;
  for (int i = 0; i < 3; ++i) {
    const double t = s.point_times[3 + i];
    const Vector6d x = s.dynamics.propagator->Propagate(ref.perilune_time, ref.perilune_state, t);
    const Vector3d r0 = x.head<3>();
    const Vector3d n = r0.cross(x.tail<3>());
    const Vector3d rp = ref.perigee_state.head<3>();
    // Time from r0 to pericentre on the step-3 conic with the pericentre at radius rp + dr along
    // the reference perigee direction; central difference with 1 km (t is smooth in r_p on the
    // scale of 1000 km; rounding ~1e-6 s / 1 km).
    constexpr double kStepKm = 1.0;
    auto t_of = [&](double dr) {
      const Vector3d rpv = (rp.norm() + dr) * rp.normalized();
      Vector6d y;
      y << r0, models::PericentreConicVelocity(r0, rpv, n, c::kGmEarth);
      return models::TimeToPeriapsis(y, c::kGmEarth);
    };
    out.r0_km[i] = r0.norm();
    out.k_conic_s_per_km2[i] = (t_of(kStepKm) - t_of(-kStepKm)) / (2.0 * kStepKm) / r0.norm();
    // The law's own correction: +-10 km of desired perigee radius (the achieved change is
    // linear in it to ~1e-3 on this scale; the event finder's 1e-9 s is negligible).
    constexpr double kLawStepKm = 10.0;
    auto flown = [&](double dr, double* rp_flown) {
      models::PerigeeTarget target = s.perigee_target;
      target.r_p += dr;
      Vector6d y = x;
      y.tail<3>() += models::PerigeeGuidance(t, x, target, models::PerigeeVariant::kOriginal,
                                             s.guidance_dynamics_exact);
      const auto rv = [](double, const Vector6d& z) { return z.head<3>().dot(z.tail<3>()); };
      const auto tp = s.dynamics.propagator->FindEvent(t, y, ref.perigee_time + 86400.0, rv);
      if (!tp) throw std::runtime_error("time-coefficient study: no perigee");
      *rp_flown = s.dynamics.propagator->Propagate(t, y, *tp).head<3>().norm();
      return *tp;
    };
    double rp_plus = 0.0, rp_minus = 0.0;
    const double dt = flown(kLawStepKm, &rp_plus) - flown(-kLawStepKm, &rp_minus);
    out.k_law_s_per_km2[i] = dt / (rp_plus - rp_minus) / r0.norm();
  }
  return out;
}

}  // namespace lincov
