#include "lincov/lunar_return/oem_export.h"

#include <gtest/gtest.h>

#include "lincov/lunar_return/lunar_return_run.h"
#include "models/time_scales.h"
#include "reports/oem.h"
#include "reports/oem_reader.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"
#include "tests/test_util.h"

namespace lincov {
namespace {

using lincov::testing::CompareMatrices;
using lincov::testing::ShippedScenario;
using lincov::testing::Tolerance;

// Oracle: an independent propagation of the reference to each epoch read back from the file
// (issue 5: "the OEM file parses back to the same states"). Epochs carry microseconds, so
// states agree to |v| * 1e-6 s ~ 1e-5 km plus the integration noise of restarting the
// integrator at other nodes (measured 1.5e-5 km): 1e-4 km (10 cm); velocities to 1e-8 km/s.
TEST(OemExport, ParsesBackToTheReference) {
  const LunarReturnScenario& s = ShippedScenario();
  OemOptions opt;
  opt.step_s = 3600.0;
  opt.creation_date = "2026-12-12T00:00:00";
  const std::string text = reports::WriteOemKvn(ReferenceOem(s, opt));
  const reports::Oem oem = reports::ParseOemKvn(text);
  ASSERT_EQ(oem.segments.size(), 1u);
  const auto& seg = oem.segments[0];
  EXPECT_EQ(seg.time_system, "TDB");
  EXPECT_EQ(seg.center_name, "EARTH");
  EXPECT_GT(seg.states.size(), 58u);  // hourly over 57.6 h plus events
  for (const Event& e : s.events) {
    const std::string epoch = OemEpoch(e.t);
    const auto it =
        std::find_if(seg.states.begin(), seg.states.end(),
                     [&](const reports::OemEpochState& st) { return st.epoch == epoch; });
    ASSERT_NE(it, seg.states.end()) << epoch;
    const Vector6d x_file(it->x, it->y, it->z, it->vx, it->vy, it->vz);
    const Vector6d x_ref = s.table->State(e.t);
    EXPECT_LT((x_file.head<3>() - x_ref.head<3>()).norm(), 1e-4) << epoch;
    EXPECT_LT((x_file.tail<3>() - x_ref.tail<3>()).norm(), 1e-8) << epoch;
  }
  EXPECT_EQ(seg.start_time, OemEpoch(s.t_tei()));
}

TEST(OemExport, CovarianceBlocksRoundTrip) {
  const LunarReturnScenario& s = ShippedScenario();
  const FixedLandingSite fls(*s.table, s.t_perigee(), s.psi_p);
  const EngineResult run =
      RunLinearCovariance(MakeEngineSetup(s, s.config.cases[3], WUpdate::kC5), fls);
  OemOptions opt;
  opt.covariances = &run;
  opt.covariance_label = "case 1b FLS";
  const reports::Oem oem = reports::ParseOemKvn(reports::WriteOemKvn(ReferenceOem(s, opt)));
  const auto& covs = oem.segments[0].covariances;
  ASSERT_EQ(covs.size(), 2 * run.corrections.size());
  const Matrix6d w = reports::UnpackLowerTriangle(covs[0].lower);
  EXPECT_TRUE(CompareMatrices(w, run.corrections[0].W_c4_after.matrix, 0.0));  // exact round trip
  EXPECT_NE(covs[1].comment.find("P (estimation errors)"), std::string::npos);
}

}  // namespace
}  // namespace lincov
