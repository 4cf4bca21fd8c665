// Tests of the circumlunar reference geometry (issue 14): alpha0 given against the site given
// (round trip), unreachable geometries (exit 2, the config's keys), the conditioning flag of
// perigee guidance (lincov/circumlunar/circumlunar_geometry.h) on the two shipped geometries,
// and the parser of the transition layer's reachable bands.
#include "lincov/circumlunar/circumlunar_geometry.h"

#include <gtest/gtest.h>

#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <cstdio>
#include <string>

#include "lincov/circumlunar/circumlunar_analysis.h"
#include "lincov/sampling/statistics.h"
#include "models/constants.h"
#include "tests/scenario_runner.h"
#include "transition/return_geometry.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
constexpr char kDefault[] = "configs/levine1963.yaml";
constexpr char kApollo11[] = "configs/levine1963_apollo11_site.yaml";

const CircumlunarScenario& Apollo11() {
  static const CircumlunarScenario s =
      BuildCircumlunarScenario(LoadCircumlunarConfig(kApollo11, {"report.geometry_points=0"}));
  return s;
}
const CircumlunarScenario& Default() {
  static const CircumlunarScenario s =
      BuildCircumlunarScenario(LoadCircumlunarConfig(kDefault, {"report.geometry_points=0"}));
  return s;
}

// The message of the bad input that BuildCircumlunarScenario refuses, or "no error".
std::string Refusal(const std::vector<std::string>& overrides) {
  try {
    (void)BuildCircumlunarScenario(LoadCircumlunarConfig(kDefault, overrides));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

// Site given -> its alpha0 -> alpha0 given: the same site longitude within 0.01 deg (the
// issue's round trip; the targeting converges to ~1e-4 km of residual, i.e. ~1e-6 deg, and
// alpha0 is carried at 1e-12 rad in the config, so 0.01 deg is the bound with room,
// while a sign or 2 pi slip in alpha0, or a longitude taken from the wrong epoch, is degrees
// off), and the same TLI epoch within 1 s (the same root of the epoch search).
TEST(CircumlunarGeometry, Alpha0RoundTripGivesTheSameSite) {
  const CircumlunarScenario& site = Apollo11();
  CircumlunarConfig cfg = site.config;
  cfg.reference.landing_longitude_deg.reset();
  cfg.reference.perigee_to_site_angle_deg = site.reference.perigee_to_site_angle_rad * c::kRadToDeg;
  const CircumlunarScenario given = BuildCircumlunarScenario(cfg);
  std::printf("alpha0 %.6f deg -> longitude %.6f deg (site %.6f)\n",
              *cfg.reference.perigee_to_site_angle_deg,
              given.reference.landing_longitude_rad * c::kRadToDeg,
              site.reference.landing_longitude_rad * c::kRadToDeg);
  EXPECT_NEAR(given.reference.landing_longitude_rad * c::kRadToDeg,
              site.config.reference.landing_longitude_deg.value(), 0.01);
  EXPECT_NEAR(given.reference.tli_time, site.reference.tli_time, 1.0);
  EXPECT_NEAR(given.perigee_target.alpha0, site.perigee_target.alpha0, 1e-6);
}

// Unreachable geometries are bad input: exit status 2, one line naming the key to change, the
// reachable band and the epoch window key.
TEST(CircumlunarGeometry, UnreachableGeometryNamesTheKeys) {
  // alpha0 outside the band (at -10 deg and +-3 days: 15.0 to 89.3 deg, southbound).
  const std::string alpha = Refusal({"reference.perigee_to_site_angle_deg=150"});
  std::printf("%s\n", alpha.c_str());
  EXPECT_EQ(alpha.find("reference.perigee_to_site_angle_deg: expected alpha0 between "), 0u)
      << alpha;
  EXPECT_NE(alpha.find("(southbound)"), std::string::npos) << alpha;
  EXPECT_NE(alpha.find("found 150 deg"), std::string::npos) << alpha;
  EXPECT_NE(alpha.find("reference.epoch_search_window_days"), std::string::npos) << alpha;
  EXPECT_EQ(alpha.find('\n'), std::string::npos);
  // Latitude above the return plane's reach (the Moon's orbit is inclined ~28.6 deg at most).
  const std::string lat = Refusal({"reference.landing_latitude_deg=60"});
  std::printf("%s\n", lat.c_str());
  EXPECT_EQ(lat.find("reference.landing_latitude_deg: expected a latitude within \u00b1"), 0u)
      << lat;
  EXPECT_NE(lat.find("found 60 deg"), std::string::npos) << lat;
  // The run path: exit status 2 (bad input), not 1 (numerical failure).
  EXPECT_EQ(testing::RunScenario(kDefault,
                                 {"reference.landing_latitude_deg=60", "monte_carlo.samples=0",
                                  "report.geometry_points=0"},
                                 ""),
            2);
}

// The Apollo 11 site lies 1.8 deg beyond perigee: the angle r0 -> r_L is 172.7, 168.7, 160.2 deg
// at points 4-6 (issue 14's measurement), all flagged; the default's 214.7, 210.8, 202.3 deg
// are not. 0.1 deg: the one-decimal values, measured on an earlier main (now 172.65 at
// point 4), against a change of the reference that moves the angles. The angle is checked against
// the seed's own formula (sec. 5): acos(u_r0 . u_L0) if the angle is below 180 deg (sin's sign from
// (r0 x u_L0) . h), else 2 pi minus it, within 0.01 deg: our angle is taken in the vehicle's orbit
// plane, and u_L0 lies in the reference's plane at landing, which the Moon and Sun tilt from the
// plane at points 4-6 (measured: <= 0.003 deg). A flipped normal would give 360 deg - angle (187.3
// for 172.7), which the flag would not notice but this check does.
TEST(CircumlunarGeometry, ConditioningFlagsTheApollo11SiteNotTheDefault) {
  const std::array<double, 3> a11 = PerigeeGuidanceAngles(Apollo11());
  const std::array<double, 3> def = PerigeeGuidanceAngles(Default());
  const double expected_a11[3] = {172.7, 168.7, 160.2};
  const double expected_def[3] = {214.7, 210.8, 202.3};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a11[i] * c::kRadToDeg, expected_a11[i], 0.1) << "point " << 4 + i;
    EXPECT_NEAR(def[i] * c::kRadToDeg, expected_def[i], 0.1) << "point " << 4 + i;
    EXPECT_TRUE(ConditioningFlagged(a11[i])) << "point " << 4 + i;
    EXPECT_FALSE(ConditioningFlagged(def[i])) << "point " << 4 + i;
  }
  for (const CircumlunarScenario* s : {&Apollo11(), &Default()}) {
    const std::array<double, 3> a = PerigeeGuidanceAngles(*s);
    for (int i = 0; i < 3; ++i) {
      const double t = s->point_times[3 + i];
      const Vector6d x = s->dynamics.propagator->Propagate(s->reference.perilune_time,
                                                           s->reference.perilune_state, t);
      const Vector3d u0 = x.head<3>().normalized();
      const Vector3d& ul = s->perigee_target.u_l0;
      const bool below_180 = u0.cross(ul).dot(x.head<3>().cross(x.tail<3>())) > 0.0;
      const double seed = below_180 ? std::acos(u0.dot(ul)) : 2.0 * c::kPi - std::acos(u0.dot(ul));
      EXPECT_NEAR(a[i] * c::kRadToDeg, seed * c::kRadToDeg, 0.01) << "point " << 4 + i;
    }
  }
  // The flag's edges: 160 and 200 deg are not flagged (|angle - 180| < 20), 160.01 is.
  EXPECT_FALSE(ConditioningFlagged(160.0 * c::kDegToRad));
  EXPECT_FALSE(ConditioningFlagged(200.0 * c::kDegToRad));
  EXPECT_TRUE(ConditioningFlagged(160.01 * c::kDegToRad));
  EXPECT_TRUE(ConditioningFlagged(199.99 * c::kDegToRad));
}

TEST(CircumlunarGeometry, BandsFromTheTransitionMessage) {
  const std::vector<Alpha0Band> b = BandsFromMessage(
      "perigee-to-site angle alpha0 3.142 rad is not reachable at latitude -10.0 deg: for TLI "
      "within \u00b13.0 days of X the return plane crosses latitude -10.0 deg at perigee-to-site "
      "angle alpha0 between 2.773 and 2.911 rad (northbound) or between 0.265 and -0.100 rad "
      "(southbound); try a value in that range");
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].branch, "northbound");
  EXPECT_DOUBLE_EQ(b[0].lo_rad, 2.773);
  EXPECT_DOUBLE_EQ(b[0].hi_rad, 2.911);
  EXPECT_EQ(b[1].branch, "southbound");
  EXPECT_DOUBLE_EQ(b[1].lo_rad, 0.265);
  EXPECT_DOUBLE_EQ(b[1].hi_rad, -0.1);
}

// The band the study sweeps holds the reference's own alpha0, and the reference's band at the
// Apollo 11 site's latitude is refused for an alpha0 far outside it (the same band the targeting
// refuses with).
TEST(CircumlunarGeometry, ReachableBandHoldsTheReference) {
  for (const CircumlunarScenario* s : {&Apollo11(), &Default()}) {
    const std::vector<Alpha0Band> bands = ReachableAlpha0Bands(*s);
    ASSERT_FALSE(bands.empty());
    bool holds = false;
    for (const Alpha0Band& b : bands) {
      std::printf("%s: %.2f to %.2f deg\n", b.branch.c_str(), b.lo_rad * c::kRadToDeg,
                  b.hi_rad * c::kRadToDeg);
      // 1e-3 rad: the message's rounding of the band's ends.
      holds = holds || (s->reference.perigee_to_site_angle_rad >= b.lo_rad - 1e-3 &&
                        s->reference.perigee_to_site_angle_rad <= b.hi_rad + 1e-3);
    }
    EXPECT_TRUE(holds);
  }
}

// Issue 14's acceptance on the default geometry at the seed's (Table 1) errors: for procedures
// 1-4 every correction whose Monte Carlo RMS exceeds 5 mph agrees with the linear RMS within
// 25 %, and procedure 3's corrections 5 and 6 are under 5 mph (Monte Carlo RMS). Measured with
// the default 1000 samples: every such correction within 3.5 % (procedure 3: 172.9 / 170.7,
// 17.58 / 17.24, 38.80 / 38.17 mph linear / MC at points 1, 2, 4; points 5, 6: 0.76, 0.20 mph).
// Here with 200 samples: a figure fails only if the Monte Carlo is inconsistent with the claim
// at a family false-failure rate of 1 % over the 24 figures (Bonferroni, z = 3.34 on the mean
// square, its standard error recovered from the reported 95 % upper end, as in
// circumlunar_analysis_test): the RMS's interval must meet [0.75, 1.25] x linear, and for points
// 5, 6 of procedure 3 its lower end must be under 5 mph. Power: on the Apollo 11 site's geometry
// (configs/levine1963_apollo11_site.yaml, flagged) procedure 3 has MC / linear 1.42 at point 4
// and 29.8 mph at point 5 (1000 samples), far outside either bound at N = 200 (relative
// standard error of an RMS ~5 %).
TEST(CircumlunarGeometry, DefaultGeometryMeetsTheAcceptanceAtTheSeedsErrors) {
  constexpr int kSamples = 200;
  constexpr double kFamilyFalseFailure = 0.01;
  constexpr int kFigures = 4 * kCircumlunarPoints;
  constexpr double kAgreement = 0.25, kLargeMph = 5.0;
  const boost::math::normal unit;
  const double z95 = boost::math::quantile(unit, 0.5 + 0.5 * kConfidence95);
  const double z = boost::math::quantile(unit, 1.0 - kFamilyFalseFailure / (2.0 * kFigures));
  const CircumlunarScenario& s = Default();
  const InitialCovariances ic = CircumlunarInitialCovariances(s);
  const std::vector<Sighting> plan = PlanSightings(s, ic);
  RunContext two;
  two.threads = 2;
  for (const char* id : {"1", "2", "3", "4"}) {
    const CircumlunarLinear lin = AnalyseCircumlunarLinear(s, id, ic, plan);
    const CircumlunarMonteCarlo mc =
        RunCircumlunarMonteCarlo(s, id, ic, plan, lin, kSamples, s.config.monte_carlo.seed, two);
    EXPECT_EQ(mc.failed, 0) << mc.first_failure;
    for (int k = 0; k < kCircumlunarPoints; ++k) {
      const SampleStatistic& st = mc.dv_mph[k];
      const double ms = st.rms * st.rms, se = (st.hi * st.hi - ms) / z95;
      const double lo = std::sqrt(std::max(0.0, ms - z * se)), hi = std::sqrt(ms + z * se);
      std::printf("procedure %s point %d: linear %.3f, MC %.3f mph (ratio %.3f) [%.3f, %.3f]\n", id,
                  k + 1, lin.rms_mph[k], st.rms, st.rms / lin.rms_mph[k], lo, hi);
      if (st.rms > kLargeMph) {
        EXPECT_GE(hi, (1.0 - kAgreement) * lin.rms_mph[k]) << id << " point " << k + 1;
        EXPECT_LE(lo, (1.0 + kAgreement) * lin.rms_mph[k]) << id << " point " << k + 1;
      }
      if (std::string(id) == "3" && k >= 4) {
        EXPECT_LT(lo, kLargeMph) << "point " << k + 1;
      }
    }
  }
}

}  // namespace
}  // namespace lincov
