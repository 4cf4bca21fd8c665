#include "lincov/lunar_return/lunar_return.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "lincov/config/config_error.h"
#include "models/constants.h"
#include "models/kepler.h"
#include "models/time_scales.h"

namespace lincov {
namespace c = lincov::constants;

double LunarReturnScenario::HoursAfterTei(double t) const {
  return (t - reference.tei_time) / c::kSecondsPerHour;
}

Matrix6d LunarReturnScenario::InjectionCovariance(const CaseConfig& cs) const {
  Matrix6d m = Matrix6d::Zero();
  if (cs.injection == InjectionKind::kStandard) {
    m = config.injection.standard;
  } else {
    const double sr = config.injection.spherical_position_sigma_km;
    const double sv = config.injection.spherical_velocity_sigma_mps * 1e-3;
    m.diagonal() << sr * sr, sr * sr, sr * sr, sv * sv, sv * sv, sv * sv;
  }
  return cs.k_sigma * m;
}

transition::LunarReturnSpec MakeLunarReturnSpec(const ScenarioConfig& config) {
  const ReferenceConfig& r = config.reference;
  transition::LunarReturnSpec spec;
  spec.tei_epoch_guess_tdb = models::UtcIsoToTdbSeconds(r.epoch_utc);
  spec.parking_radius_km = c::kRadiusMoon + r.parking_orbit_altitude_km;
  spec.tei_to_entry_s = r.tei_to_entry_h * c::kSecondsPerHour;
  spec.entry_radius_km = c::kEntryRadius;
  spec.perigee_radius_km = c::kRadiusEarth + r.vacuum_perigee_altitude_km;
  spec.site = models::LandingSite::FromGeodetic(r.landing_latitude_deg * c::kDegToRad,
                                                r.landing_longitude_deg * c::kDegToRad);
  spec.phi_guess_rad = r.entry_range_angle_guess_rad;
  return spec;
}

namespace {

// reference.oem: the imported reference (its TEI, entry, the site on its track) and our drift
// from it; the spec's times and perigee radius become the file's.
void ImportReference(LunarReturnScenario* s) {
  const ReferenceConfig& r = s->config.reference;
  const OemReference& oem = *r.oem_states;
  const transition::StateInterpolator states = oem.Interpolator();
  transition::ImportedLunarReturn imported;
  try {
    imported = transition::ImportLunarReturn(states, oem.entry_time, s->dynamics,
                                             r.landing_latitude_deg * c::kDegToRad,
                                             r.entry_range_angle_guess_rad);
  } catch (const transition::SiteNotOnTrack& e) {
    throw ConfigError(s->config.source_path, "reference.landing_latitude_deg", e.what());
  }
  if (!(imported.drift.at_entry_km <= r.oem_max_drift_km)) {
    throw ConfigError(
        s->config.source_path, "reference.oem",
        fmt::format("expected our dynamics from the imported TEI state within "
                    "reference.oem_max_drift_km = {} km of the imported entry state ({}), found "
                    "{:.6g} km",
                    r.oem_max_drift_km, oem.path, imported.drift.at_entry_km));
  }
  s->reference = imported.reference;
  s->oem_drift = imported.drift;
  s->spec.perigee_radius_km = models::PerigeeRadius(s->reference.entry_state, c::kGmEarth);
  s->spec.site = s->reference.site;
}

}  // namespace

LunarReturnScenario BuildLunarReturn(const ScenarioConfig& config) {
  LunarReturnScenario s;
  s.config = config;
  s.spec = MakeLunarReturnSpec(config);
  transition::PropagatorOptions options;
  options.rel_tol = config.dynamics.rel_tol;
  options.abs_tol = config.dynamics.abs_tol;
  const auto& bodies = config.dynamics.third_bodies;
  const bool moon = std::find(bodies.begin(), bodies.end(), "moon") != bodies.end();
  const bool sun = std::find(bodies.begin(), bodies.end(), "sun") != bodies.end();
  const OemReference* oem = config.reference.oem_states.get();
  if (oem != nullptr) {
    // The file's span: the dynamics' ephemeris and Earth orientation about its TEI.
    s.spec.tei_epoch_guess_tdb = oem->times.front();
    s.spec.tei_to_entry_s = oem->entry_time - oem->times.front();
  }
  s.dynamics = transition::MakeLunarReturnDynamics(s.spec, options, moon, sun);
  if (oem != nullptr) {
    ImportReference(&s);
  } else {
    s.reference = transition::TargetLunarReturn(s.spec, s.dynamics);
  }

  s.events = BuildSchedule(config.schedule, s.reference.tei_time);
  for (const Event& e : s.events) {
    if (e.t >= s.reference.perigee_time) {
      throw std::invalid_argument(
          EventName(e) + " at " + std::to_string(e.t_h) + " h is not before reference perigee (" +
          std::to_string(s.HoursAfterTei(s.reference.perigee_time)) + " h after TEI)");
    }
  }
  std::vector<double> nodes;
  for (const Event& e : s.events) nodes.push_back(e.t);
  nodes.push_back(s.reference.entry_time);
  nodes.push_back(s.reference.perigee_time);
  if (oem != nullptr) {
    // STMs along the imported states up to entry, along our dynamics from the entry state after.
    const transition::StateInterpolator states = oem->Interpolator();
    const transition::LunarReturnReference& ref = s.reference;
    const transition::Propagator& prop = *s.dynamics.propagator;
    s.table = std::make_unique<transition::StmTable>(
        prop, ref.tei_time, nodes, [&](double t) -> Vector6d {
          return t <= ref.entry_time ? states.State(t)
                                     : prop.Propagate(ref.entry_time, ref.entry_state, t);
        });
  } else {
    s.table = std::make_unique<transition::StmTable>(*s.dynamics.propagator, s.reference.tei_time,
                                                     s.reference.tei_state, nodes);
  }

  // Observation geometry at the reference (H, Q of App. B).
  s.observation_noise.base_sigma_arcsec = config.errors.observation_base_sigma_arcsec;
  s.observation_noise.gamma_coefficient = config.errors.observation_subtense_coeff;
  for (const Event& e : s.events) {
    if (e.kind != EventKind::kObservation) continue;
    const Vector3d r = s.table->State(e.t).head<3>();
    const Vector3d moon_r = s.dynamics.ephemeris->Position(models::Body::kMoon, e.t);
    const models::BodyChoice body = models::ResolveBody(e.body, r, moon_r);
    s.observed_bodies.push_back(body);
    s.measurements.push_back(models::ObserveChosenBody(body, r, moon_r, s.observation_noise));
  }

  // Arrival parameters and psi_p (A9) at the reference.
  s.arrival.site_unit_ref = s.reference.landing_site_unit_gcrs;
  s.arrival.landing_time_ref = s.reference.landing_time;
  s.arrival.pole = s.dynamics.earth->Pole();
  s.arrival.perigee_radius = s.spec.perigee_radius_km;
  s.arrival.entry_radius = s.spec.entry_radius_km;
  s.arrival.perigee_time_ref = s.reference.perigee_time;
  // V_p of the reference's entry conic (the arrival map's conic), not of the integrated perigee.
  const double r_e = s.reference.entry_state.head<3>().norm();
  const double v_e = s.reference.entry_state.tail<3>().norm();
  const double energy = 0.5 * v_e * v_e - c::kGmEarth / r_e;
  const double v_p = std::sqrt(2.0 * (energy + c::kGmEarth / s.spec.perigee_radius_km));
  s.zeta_ref << s.reference.entry_range_angle, s.reference.azimuth, s.reference.landing_time, v_p;
  s.psi_p = models::ArrivalJacobian(s.zeta_ref, s.arrival);

  s.mechanization.cutoff_sigma_kms = config.errors.cutoff_sigma_mps * 1e-3;
  s.mechanization.proportional_sigma = config.errors.proportional_sigma;
  s.mechanization.pointing_sigma_rad = config.errors.pointing_sigma_deg * c::kDegToRad;
  const double sm = config.errors.measurement_sigma_mps * 1e-3;
  s.S_M = sm * sm * Matrix3d::Identity();
  return s;
}

}  // namespace lincov
