#include "lincov/circumlunar/circumlunar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "models/constants.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
constexpr double kMphPerKms = c::kSecondsPerHour / c::kKmPerStatuteMile;

const CircumlunarScenario& Scenario() {
  static const CircumlunarScenario s =
      BuildCircumlunarScenario(LoadCircumlunarConfig("configs/levine1963.yaml"));
  return s;
}

TEST(Circumlunar, PointsInOrder) {
  const auto& s = Scenario();
  for (int k = 1; k < kCircumlunarPoints; ++k) EXPECT_LT(s.point_times[k - 1], s.point_times[k]);
  EXPECT_LT(s.point_times[2], s.reference.perilune_time);
  EXPECT_GT(s.point_times[2], s.reference.perilune_time - 2.0 * c::kSecondsPerHour);
}

TEST(Circumlunar, PerfectCorrections) {
  const auto& s = Scenario();
  std::array<PerfectRun, 4> runs;
  const char* ids[] = {"1", "2", "3", "4"};
  for (int i = 0; i < 4; ++i) {
    runs[i] = RunPerfect(s, ids[i]);
    std::printf("procedure %s:", ids[i]);
    for (const auto& dv : runs[i].dv) std::printf(" %.4g", dv.norm() * kMphPerKms);
    std::printf(" mph\n");
  }
  // Point 1: position guidance on the reference itself aims where the estimate already goes:
  // zero to the integrator's noise (1e-9 km over 45 h -> < 1e-6 mph); seed: 0.006 mph.
  EXPECT_LT(runs[0].dv[0].norm() * kMphPerKms, 1e-3);
  // Seed 000 sec. 7 trend: improved perigee guidance (procedure 3) cuts corrections 5 and 6 by
  // at least 5x against procedure 1 (seed: 16, 21 -> 1, 4 mph; issue 8 acceptance).
  for (int k : {4, 5}) EXPECT_LT(5.0 * runs[2].dv[k].norm(), runs[0].dv[k].norm()) << k + 1;
}

TEST(Circumlunar, TimeCoefficientStudy) {
  // The conic's (d t_p / d r_p) / r_o at points 4-6 (s/km^2), printed for the units choice of
  // sec. 7's 16e-10; it must be finite and of one sign along the return leg.
  const TimeCoefficientStudy tc = StudyTimeCoefficient(Scenario());
  // Sec. 7's 16e-10 in hours and statute miles, in s/km^2.
  const double k_seed = 16e-10 * c::kSecondsPerHour / (c::kKmPerStatuteMile * c::kKmPerStatuteMile);
  for (int i = 0; i < 3; ++i) {
    std::printf("point %d: r0 %.0f km, k_conic %.4g, k_law %.4g s/km^2 (seed in h/mi^2: %.4g)\n",
                4 + i, tc.r0_km[i], tc.k_conic_s_per_km2[i], tc.k_law_s_per_km2[i], k_seed);
    EXPECT_TRUE(std::isfinite(tc.k_conic_s_per_km2[i]));
    EXPECT_GT(tc.k_conic_s_per_km2[i] * tc.k_conic_s_per_km2[0], 0.0);
    // The units question of the issue: the change in perigee time that the law's own
    // correction makes matches 16e-10 in h/mi^2 (measured 2.24, 2.22, 2.52e-6 s/km^2 against
    // 2.22e-6 at points 4, 5, 6); 20 % allows the formula's being "empirical" (it ignores the
    // variation with r_o that the point-6 value shows), while the next candidate units, h/km^2
    // and s/ft^2, are 2.6x and 7700x off.
    EXPECT_NEAR(tc.k_law_s_per_km2[i], k_seed, 0.2 * k_seed) << "point " << 4 + i;
  }
}

TEST(CircumlunarConfig, RejectsUnknownKey) {
  try {
    LoadCircumlunarConfigFromString("scenario: circumlunar\npoints:\n  point7_h: 3\n", "x.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).substr(0, 17), "x.yaml:3:3: point");
  }
}

TEST(CircumlunarConfig, OverrideChangesOneKeyAndKeepsTheRest) {
  // Regression: the override walk once assigned through a yaml-cpp reference and replaced the
  // whole tree with the section.
  const CircumlunarConfig cfg = LoadCircumlunarConfig(
      "configs/levine1963.yaml", {"initial_errors.scale=0.1", "monte_carlo.samples=7"});
  EXPECT_EQ(cfg.initial_errors.scale, 0.1);
  EXPECT_EQ(cfg.monte_carlo.samples, 7);
  EXPECT_EQ(cfg.reference.perilune_altitude_km, 150.0);
  EXPECT_EQ(cfg.initial_errors.deviation_velocity_mph[0], 15.62);
}

TEST(CircumlunarConfig, RejectsBadNumbers) {
  const std::string base = "scenario: circumlunar\n";
  auto message = [&](const std::string& text) {
    try {
      LoadCircumlunarConfigFromString(base + text, "x.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("monte_carlo:\n  samples: 2.5\n")
                .find("monte_carlo.samples: expected an "
                      "integer"),
            std::string::npos);
  EXPECT_NE(message("initial_errors:\n  deviation_position_mi: [1, 2]\n")
                .find("initial_errors.deviation_position_mi: expected a list of 3"),
            std::string::npos);
  EXPECT_NE(message("navigation:\n  min_star_horizon_deg: 50\n  max_star_horizon_deg: 40\n")
                .find("navigation.max_star_horizon_deg"),
            std::string::npos);
}

}  // namespace
}  // namespace lincov
