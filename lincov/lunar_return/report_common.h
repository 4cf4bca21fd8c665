#pragma once
// What the lunar-return report's files share (tables, augmented tables, figures and page): the
// law group names, the RMS of a covariance's position and velocity blocks, case lookup.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "lincov/lunar_return/lunar_return_run.h"

namespace lincov::report_common {

inline constexpr char kFta[] = "Fixed time of arrival";
inline constexpr char kFls[] = "Fixed landing site";

/// sqrt(tr) of the position block (km) of a 6x6 covariance (km^2 ..); a trace that rounding left
/// a few ulps below zero gives 0.
inline double PositionRms(const Matrix6d& m) {
  return std::sqrt(std::max(m.topLeftCorner<3, 3>().trace(), 0.0));
}
/// sqrt(tr) of the velocity block (km/s).
inline double VelocityRms(const Matrix6d& m) {
  return std::sqrt(std::max(m.bottomRightCorner<3, 3>().trace(), 0.0));
}

/// The largest number of corrections of any case and law.
inline std::size_t MaxCorrections(const LunarReturnResults& r) {
  std::size_t n = 0;
  for (const CaseResult& cr : r.cases) {
    n = std::max({n, cr.fta.corrections_rms_mps.size(), cr.fls.corrections_rms_mps.size()});
  }
  return n;
}

/// The case of `r` with id `id`, or null.
inline const CaseResult* FindCase(const LunarReturnResults& r, const std::string& id) {
  for (const CaseResult& cr : r.cases) {
    if (cr.config.id == id) return &cr;
  }
  return nullptr;
}

}  // namespace lincov::report_common
