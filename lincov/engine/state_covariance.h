#pragma once
// A state covariance with its epoch and frame (issue 13 item 5), the value the engine returns
// and the OEM export writes, as Orekit's StateCovariance: {TDB epoch, frame, 6x6}, so a matrix
// never travels without the time and axes it belongs to.
//
//   matrix: 6x6 covariance of [x y z vx vy vz] about the frame's centre, in the frame's axes;
//           units km^2 (position-position), km^2/s (position-velocity), km^2/s^2
//           (velocity-velocity). Symmetric positive semi-definite (the engine's W, P of the
//           seed's App. C (C1)-(C5)).
//
// Example:
//   const StateCovariance& w = result.corrections[0].W_c4_after;
//   double pos_rms_km = std::sqrt(w.matrix.topLeftCorner<3, 3>().trace());
//   fmt::print("{} at {} s TDB in {}\n", pos_rms_km, w.epoch_tdb_s, CcsdsRefFrame(w.frame));
#include <string_view>

#include "models/types.h"

namespace lincov {

/// The inertial frames a covariance of this project is expressed in.
enum class CovarianceFrame {
  /// Geocentric inertial, the project's EME2000/ICRF-aligned axes (GCRS to ~20 mas): the lunar
  /// return and circumlunar states. CCSDS: CENTER_NAME EARTH, REF_FRAME EME2000.
  kGcrs,
  /// Moon-centred inertial, ICRF-aligned axes. CCSDS has no annex name for it: CENTER_NAME
  /// MOON, REF_FRAME ICRF.
  kMoonInertial,
  /// Mars-centred inertial, ICRF-aligned axes: the Mars approach. CCSDS 502.0 annex A's MCI
  /// ("Mars Centered Inertial"), CENTER_NAME MARS.
  kMarsInertial,
};

/// CCSDS 502.0 annex A REF_FRAME name of `frame` (written as REF_FRAME and COV_REF_FRAME).
constexpr std::string_view CcsdsRefFrame(CovarianceFrame frame) {
  switch (frame) {
    case CovarianceFrame::kGcrs:
      return "EME2000";
    case CovarianceFrame::kMoonInertial:
      return "ICRF";
    case CovarianceFrame::kMarsInertial:
      return "MCI";
  }
  return "";
}

/// CCSDS CENTER_NAME of `frame`'s origin.
constexpr std::string_view CcsdsCenterName(CovarianceFrame frame) {
  switch (frame) {
    case CovarianceFrame::kGcrs:
      return "EARTH";
    case CovarianceFrame::kMoonInertial:
      return "MOON";
    case CovarianceFrame::kMarsInertial:
      return "MARS";
  }
  return "";
}

/// A 6x6 state covariance at a TDB epoch in one frame (units and layout in the file comment).
struct StateCovariance {
  double epoch_tdb_s{0.0};                        ///< TDB seconds past J2000
  CovarianceFrame frame{CovarianceFrame::kGcrs};  ///< centre and axes of `matrix`
  Matrix6d matrix{Matrix6d::Zero()};              ///< km^2, km^2/s, km^2/s^2
};

}  // namespace lincov
