// The conditioning diagnostics of the FLS family (lincov/conditioning.h) on the two shipped
// geometries: the Apollo 11 site, whose correction 1 lies on the anti-site axis (issue 14
// measured 0.00 deg), and the default, chosen with every correction >= 10 deg from -u_L.
#include "lincov/lunar_return/conditioning.h"

#include <gtest/gtest.h>

#include <cmath>

#include "models/constants.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"

namespace lincov {
namespace {

namespace c = lincov::constants;
using lincov::testing::Apollo11SiteScenario;
using lincov::testing::ShippedScenario;

// Oracle: 180 deg minus the angle to +u_L by acos of the reference's unit vectors at each
// correction time (an independent formula: atan2 of -u_L in the code). 1e-6 deg is acos's
// round-off at these angles (> 0.01 deg, where acos loses ~1e-8 rad). A sign slip (+u_L) gives
// 180 - x and fails; so does the position at the wrong node (tens of degrees between nodes).
void ExpectAnglesFromReference(const LunarReturnScenario& s) {
  const std::vector<CorrectionConditioning> rows = ComputeConditioning(s);
  ASSERT_EQ(rows.size(), s.config.schedule.corrections.size());
  const Vector3d u_l = s.reference.landing_site_unit_gcrs;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double t = s.t_tei() + s.config.schedule.corrections[i].time_h * c::kSecondsPerHour;
    const Vector3d r = s.table->State(t).head<3>().normalized();
    const double expected = 180.0 - std::acos(r.dot(u_l)) * c::kRadToDeg;
    EXPECT_NEAR(rows[i].anti_site_angle_deg, expected, 1e-6) << "correction " << i + 1;
    EXPECT_EQ(rows[i].number, static_cast<int>(i + 1));
    EXPECT_NEAR(rows[i].t_h, s.config.schedule.corrections[i].time_h, 1e-9);
    EXPECT_EQ(rows[i].flagged, rows[i].anti_site_angle_deg < kAntiSiteFlagDeg);
  }
}

TEST(Conditioning, AnglesAreThoseOfTheReferenceStates) {
  ExpectAnglesFromReference(ShippedScenario());
  ExpectAnglesFromReference(Apollo11SiteScenario());
}

// Issue 14: the Apollo 11 site flags correction 1 (measured 0.02 deg) and its psi1 loses a
// direction there; the default flags none and keeps every correction >= 10 deg from -u_L
// (the acceptance rule of the default; measured 31.9 / 27.1 / 17.9 deg).
TEST(Conditioning, Apollo11SiteFlagsCorrectionOneAndTheDefaultNone) {
  const std::vector<CorrectionConditioning> apollo = ComputeConditioning(Apollo11SiteScenario());
  ASSERT_EQ(apollo.size(), 3u);
  EXPECT_TRUE(apollo[0].flagged);
  EXPECT_LT(apollo[0].anti_site_angle_deg, 1.0);
  for (const CorrectionConditioning& r : ComputeConditioning(ShippedScenario())) {
    EXPECT_FALSE(r.flagged) << "correction " << r.number;
    EXPECT_GE(r.anti_site_angle_deg, 10.0) << "correction " << r.number;
  }
  // The azimuth column |d r / d alpha| ~ |r| sin(angle) vanishes on the axis: the smallest
  // singular value of psi1 at correction 1 is measured 194 km/rad at 0.02 deg against 9850 at
  // 31.9 deg; a factor 10 separates them with margin (with the t_L column unscaled, or the
  // singular values unsorted, the comparison fails).
  const std::vector<CorrectionConditioning> dflt = ComputeConditioning(ShippedScenario());
  EXPECT_LT(10.0 * apollo[0].psi1_singular_values_km_per_rad(2),
            dflt[0].psi1_singular_values_km_per_rad(2));
  for (const auto* rows : {&apollo, &dflt}) {
    for (const CorrectionConditioning& r : *rows) {
      const Vector3d& sv = r.psi1_singular_values_km_per_rad;
      EXPECT_GE(sv(0), sv(1));
      EXPECT_GE(sv(1), sv(2));
      EXPECT_GT(sv(2), 0.0);
      EXPECT_DOUBLE_EQ(r.psi1_condition_number, sv(0) / sv(2));
    }
  }
}

// Identity: the product of the singular values is |det(psi1 diag(1, 1, 1/omega_E))|, from psi
// built here independently as Phi(t, t_p) psi_p (seed (A20)); 1e-9 relative is the SVD's
// round-off on a 3x3 with condition number < 1e4.
TEST(Conditioning, SingularValuesMultiplyToTheScaledDeterminant) {
  for (const LunarReturnScenario* s : {&ShippedScenario(), &Apollo11SiteScenario()}) {
    const std::vector<CorrectionConditioning> rows = ComputeConditioning(*s);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double t = s->t_tei() + s->config.schedule.corrections[i].time_h * c::kSecondsPerHour;
      Matrix3d psi1 = (s->table->Phi(t, s->t_perigee()) * s->psi_p).topLeftCorner<3, 3>();
      const double det = std::abs(psi1.determinant()) / c::kEarthRotationRate;
      const Vector3d& sv = rows[i].psi1_singular_values_km_per_rad;
      EXPECT_NEAR(sv.prod(), det, 1e-9 * det) << "correction " << i + 1;
    }
  }
}

TEST(Conditioning, NoteSaysWhatAFlagMeansAndNamesTheFlaggedCorrections) {
  const std::string apollo = ConditioningNote(ComputeConditioning(Apollo11SiteScenario()));
  EXPECT_NE(apollo.find("azimuth freedom"), std::string::npos) << apollo;
  EXPECT_NE(apollo.find("Flagged here: correction 1"), std::string::npos) << apollo;
  const std::string dflt = ConditioningNote(ComputeConditioning(ShippedScenario()));
  EXPECT_NE(dflt.find("No correction of this reference is flagged"), std::string::npos) << dflt;
}

}  // namespace
}  // namespace lincov
