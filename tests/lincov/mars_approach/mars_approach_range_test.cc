#include "lincov/mars_approach/mars_approach_range.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "lincov/mars_approach/mars_approach_config.h"
#include "models/approach_guidance.h"
#include "models/constants.h"
#include "models/ephemeris.h"
#include "models/kepler.h"
#include "models/time_scales.h"
#include "reports/figure.h"
#include "tests/lincov/mars_approach/mars_approach_test_util.h"
#include "tests/models/low_precision_ephemeris.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

namespace c = constants;
using testing::SmallMarsConfig;
using testing::SmallMarsResults;
using testing::SmallMarsRow;

// The vehicle-Earth range of eqs. (1)-(2) at days_from_earth after departure, on the escape
// hyperbola from the parking orbit's periapsis, against an independent two-body propagation
// (models::PropagateLagrange, Kepler's equation by its own solver) from that periapsis: from the
// seed's 5 days down to a second and to 1e-9 days (86 us, where the old bracket above the
// periapsis no longer bracketed the root and Boost's solver stopped the run). Tolerance: the
// root is closed to 1e-12 relative, the oracle's Kepler solve to ~1e-12.
TEST(MarsApproachRangeTest, RangeDeterminationRangeHoldsDownToMomentsAfterDeparture) {
  MarsApproachConfig cfg = SmallMarsConfig();
  const MarsApproachNominal n = BuildMarsApproachNominal(cfg);
  const double rp = c::kRadiusEarth + cfg.parking_altitude_km;
  const double vp =
      std::sqrt(n.v_inf_departure_kms * n.v_inf_departure_kms + 2.0 * c::kGmEarth / rp);
  Vector6d x_p;
  x_p << rp, 0.0, 0.0, 0.0, vp, 0.0;
  for (const double days : {5.0, 0.5, 1.0 / c::kSecondsPerDay, 1e-9}) {
    cfg.days_from_earth = days;
    const RangeDetermination rd = MakeRangeDetermination(cfg, n);
    const double want =
        models::PropagateLagrange(x_p, days * c::kSecondsPerDay, c::kGmEarth).head<3>().norm();
    EXPECT_NEAR(rd.r_e_km, want, 1e-11 * want) << days << " days";
    EXPECT_TRUE(std::isfinite(rd.sigma_b_moon_km)) << days << " days";
  }
}
}  // namespace
}  // namespace lincov
