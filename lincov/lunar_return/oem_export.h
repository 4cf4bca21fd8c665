#pragma once
// CCSDS OEM 2.0 export of the lunar-return reference (issue 2 item 5, issue 5 item 5): the
// reference state on a regular grid plus every event, TDB, EME2000 (= GCRS axes to ~20 mas,
// the frame GMAT, Orekit and STK expect in an OEM), and optionally the covariances W and P of one
// case and law at each event as COVARIANCE blocks (km^2, km^2/s, km^2/s^2).
#include <string>

#include "lincov/engine/engine.h"
#include "lincov/engine/state_covariance.h"
#include "lincov/lunar_return/lunar_return.h"
#include "reports/oem.h"

namespace lincov {

struct OemOptions {
  double step_s{600.0};       ///< grid spacing of the states, s
  std::string creation_date;  ///< caller's choice (not read from the clock: determinism)
  const EngineResult* covariances{nullptr};  ///< W and P after each event, if not null
  std::string covariance_label;              ///< e.g. "case 1b FLS"
};

reports::Oem ReferenceOem(const LunarReturnScenario& scenario, const OemOptions& options);

/// The OEM covariance block of `covariance`: its epoch as OemEpoch text, COV_REF_FRAME its
/// frame's CCSDS name, the lower triangle of its matrix (km^2, km^2/s, km^2/s^2), `comment`.
reports::OemCovariance OemCovarianceBlock(const StateCovariance& covariance, std::string comment);

/// TDB seconds past J2000 as an OEM epoch in TDB with microseconds.
std::string OemEpoch(double t_tdb);

}  // namespace lincov
