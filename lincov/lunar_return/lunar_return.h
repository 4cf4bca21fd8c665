#pragma once
// The lunar-return scenario of seed 001 assembled from its config: dynamics, the targeted
// reference, the event schedule, one STM table shared by every case and law, the observation
// geometry along the reference, and the arrival-parameter Jacobian psi_p (A9).
#include <memory>
#include <optional>
#include <vector>

#include "lincov/engine/schedule.h"
#include "lincov/lunar_return/scenario_config.h"
#include "models/arrival_map.h"
#include "models/earth_rotation.h"
#include "models/mechanization.h"
#include "models/observation.h"
#include "transition/imported_reference.h"
#include "transition/lunar_return_reference.h"
#include "transition/stm_table.h"

namespace lincov {

struct LunarReturnScenario {
  ScenarioConfig config;
  transition::LunarReturnSpec spec;
  transition::LunarReturnDynamics dynamics;
  transition::LunarReturnReference reference;
  std::vector<Event> events;
  /// Nodes: TEI, every event, entry, reference vacuum perigee.
  std::unique_ptr<transition::StmTable> table;
  /// Observation geometry at the reference, indexed by observation number - 1.
  std::vector<models::AngleMeasurement> measurements;
  std::vector<models::BodyChoice> observed_bodies;  ///< resolved (never kLarger)
  models::ArrivalGeometry arrival;
  Vector4d zeta_ref{Vector4d::Zero()};        ///< [phi, alpha, t_L, V_p] of the reference
  Matrix64d psi_p{Matrix64d::Zero()};         ///< (A9), by automatic differentiation
  models::MechanizationErrors mechanization;  ///< App. B, km/s and rad
  Matrix3d S_M{Matrix3d::Zero()};             ///< velocity-correction measurement, km^2/s^2
  models::ObservationNoise observation_noise;
  /// With reference.oem: how far our dynamics drift from the imported states (TEI to entry).
  std::optional<transition::ReferenceDrift> oem_drift;

  double t_tei() const { return reference.tei_time; }
  double t_perigee() const { return reference.perigee_time; }
  double HoursAfterTei(double t) const;
  /// Injection covariance of a case: k_sigma x (standard | spherical), 6x6, km^2.. km^2/s^2.
  Matrix6d InjectionCovariance(const CaseConfig& c) const;
};

/// Builds the scenario. Throws std::runtime_error (numerical: reference targeting failed) or
/// std::invalid_argument (a correction at or after reference perigee, schedule errors). With
/// reference.oem the reference is the file's (transition/imported_reference) and the STMs are
/// integrated from its states at every node; ConfigError if our dynamics drift more than
/// reference.oem_max_drift_km from it by entry, or the site's latitude is not on its track.
LunarReturnScenario BuildLunarReturn(const ScenarioConfig& config);

/// The spec of the reference from the config (unit conversion only).
transition::LunarReturnSpec MakeLunarReturnSpec(const ScenarioConfig& config);

}  // namespace lincov
