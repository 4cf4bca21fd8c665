#pragma once
// What the Mars approach tests share: the seed's config with fewer Monte Carlo samples, one run
// of it (computed once per test program), and its Table I rows.
#include <cmath>
#include <stdexcept>

#include "lincov/mars_approach/mars_approach.h"
#include "lincov/mars_approach/mars_approach_config.h"

namespace lincov::testing {

inline constexpr char kMarsConfig[] = "configs/hamer1972.yaml";

/// The seed's config with fewer Monte Carlo samples (the linear rows do not depend on them).
inline MarsApproachConfig SmallMarsConfig(int samples = 300) {
  MarsApproachConfig cfg = LoadMarsApproachConfig(kMarsConfig);
  cfg.samples = samples;
  return cfg;
}

/// RunMarsApproach(SmallMarsConfig()), once.
inline const MarsApproachResults& SmallMarsResults() {
  static const MarsApproachResults res = RunMarsApproach(SmallMarsConfig());
  return res;
}

/// The Table I row of SmallMarsResults() at T_p = tp days for pattern p.
inline const Table1Row& SmallMarsRow(double tp, MidcoursePattern p) {
  for (const auto& r : SmallMarsResults().table1) {
    if (std::abs(r.t_p_days - tp) < 1e-9 && r.pattern == p) return r;
  }
  throw std::logic_error("no Table I row at that T_p and pattern");
}

}  // namespace lincov::testing
