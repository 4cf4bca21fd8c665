#pragma once
// A lunar-return reference trajectory read from a CCSDS OEM file (`reference: {oem: FILE}` in
// the config; issue 19): the file parsed by reports/oem_reader, checked as a reference (the
// checks below), its states converted to GCRS and TDB seconds past J2000 (models/
// reference_frames: EME2000, ICRF, GCRF; UTC, TT, TDB) and its declared interpolation set up
// (transition/state_interpolation). transition/imported_reference turns it into the reference.
//
// Bad input is refused like a bad config: a ConfigError whose what() is one line
//   FILE:LINE: KEYWORD: expected X, found Y
// for syntax (the reader's errors with the file's name) and for a file that is well-formed but no
// reference: not exactly one segment; CENTER_NAME not EARTH; a REF_FRAME or TIME_SYSTEM that is
// not converted (named); no INTERPOLATION, one other than LAGRANGE or HERMITE, or a degree the
// states cannot support (Lagrange needs degree + 1 states, Hermite ceil((degree + 1) / 2));
// epochs not strictly increasing or outside START_TIME..STOP_TIME; a first state not at TEI
// (farther from the Moon than its sphere of influence); a span that does not reach entry (no
// inbound state at or below the entry radius).
#include <string>
#include <vector>

#include "models/types.h"
#include "transition/state_interpolation.h"

namespace lincov {

/// The states of an OEM reference, converted, with what the file declared.
struct OemReference {
  std::string path;              ///< the file, as named in messages
  std::vector<double> times;     ///< TDB s past J2000, strictly increasing
  std::vector<Vector6d> states;  ///< GCRS, km, km/s
  transition::InterpolationMethod method{transition::InterpolationMethod::kLagrange};
  int degree{0};            ///< INTERPOLATION_DEGREE
  double entry_time{0.0};   ///< first inbound crossing of the entry radius, TDB s
  std::string ref_frame;    ///< REF_FRAME as declared
  std::string time_system;  ///< TIME_SYSTEM as declared
  transition::StateInterpolator Interpolator() const {
    return transition::StateInterpolator(times, states, method, degree);
  }
};

/// Moon's sphere of influence (Laplace, a (m_Moon/m_Earth)^(2/5), ~66,200 km): the first state
/// of a lunar return (TEI) lies within it.
double MoonSphereOfInfluenceKm();

/// Parses and checks `text`; `source_name` is the FILE of messages. @throws ConfigError.
OemReference ParseOemReference(const std::string& text, const std::string& source_name,
                               double entry_radius_km);

/// Reads the file at `path` and parses it as above. @throws ConfigError (also for an unreadable
/// file: "FILE: expected a readable OEM file, found ...").
OemReference LoadOemReference(const std::string& path, double entry_radius_km);

}  // namespace lincov
