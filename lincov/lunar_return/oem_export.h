#pragma once
// CCSDS OEM 2.0 export of the lunar-return reference (issue 2 item 5, issue 5 item 5): the
// reference state on a regular grid plus every event, TDB, EME2000 (our GCRS states and
// covariances rotated by the IAU 2000 frame bias, models/reference_frames: ~23 mas; the frame
// GMAT, Orekit and STK expect in an OEM), the interpolation a reader should use declared
// (INTERPOLATION, INTERPOLATION_DEGREE; reference.oem reads it back), and optionally the
// covariances W and P of one case and law after each correction as COVARIANCE blocks (km^2, km^2/s,
// km^2/s^2), W or P (one kind per message, OemOptions::covariance_kind).
#include <string>

#include "lincov/engine/engine.h"
#include "lincov/engine/state_covariance.h"
#include "lincov/lunar_return/lunar_return.h"
#include "reports/oem.h"

namespace lincov {

/// Which covariance an export carries: one kind per covariance section (issue 19), so a reader
/// that keeps one matrix per epoch loses nothing and the section's first comment describes all.
enum class OemCovarianceKind {
  kDispersions,  ///< W of the (C4) recursion after each correction
  kEstimation,   ///< P after each correction
};

struct OemOptions {
  double step_s{600.0};  ///< grid spacing of the states, s
  /// INTERPOLATION and INTERPOLATION_DEGREE declared in the metadata (502.0 table 5-3).
  std::string interpolation{"LAGRANGE"};
  int interpolation_degree{8};
  /// CREATION_DATE (UTC); empty = reports::OemCreationDate() (SOURCE_DATE_EPOCH or the clock).
  std::string creation_date;
  const EngineResult* covariances{nullptr};  ///< W or P after each correction, if not null
  OemCovarianceKind covariance_kind{OemCovarianceKind::kDispersions};
  std::string covariance_label;  ///< e.g. "case 1b FLS"
};

/// Where `lincov run --oem FILE` writes the P export next to FILE (which holds W):
/// DIR/STEM_P.EXT, e.g. "out/ref.oem" -> "out/ref_P.oem".
std::string EstimationOemPath(const std::string& path);

reports::Oem ReferenceOem(const LunarReturnScenario& scenario, const OemOptions& options);

/// The OEM covariance block of `covariance`: its epoch as OemEpoch text, COV_REF_FRAME its
/// frame's CCSDS name, the lower triangle of its matrix (km^2, km^2/s, km^2/s^2; a GCRS matrix
/// rotated to EME2000, B C B^T with B the frame bias on both halves), `comment`.
reports::OemCovariance OemCovarianceBlock(const StateCovariance& covariance, std::string comment);

/// TDB seconds past J2000 as an OEM epoch in TDB with microseconds.
std::string OemEpoch(double t_tdb);

}  // namespace lincov
