#pragma once
// The units of the circumlunar report: the seed's imperial ones (mph, statute miles) or SI
// (m/s, km), by the config's report_units.
#include <string>

#include "models/constants.h"

namespace lincov {

/// Factors from the seed's units to the report's, and the report's unit names.
struct CircumlunarUnits {
  double speed{1.0};  ///< report units per mph
  double dist{1.0};   ///< report units per statute mile
  const char* speed_unit{"mph"};
  const char* dist_unit{"mi"};
};

/// "si": m/s and km; anything else (the config's default "imperial"): mph and statute miles.
inline CircumlunarUnits CircumlunarUnitsOf(const std::string& name) {
  namespace c = lincov::constants;
  if (name == "si") {
    return {c::kKmPerStatuteMile * c::kMetersPerKm / c::kSecondsPerHour, c::kKmPerStatuteMile,
            "m/s", "km"};
  }
  return {};
}

}  // namespace lincov
