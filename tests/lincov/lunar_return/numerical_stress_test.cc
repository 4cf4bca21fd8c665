// Issue 7 item 5: numerical stress. Every run must either finish with finite, symmetric PSD
// covariances (no PSD warnings) or stop with a NumericalError naming the event — never a NaN
// table.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lincov/lunar_return/config_loader.h"
#include "lincov/lunar_return/lunar_return.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/sampling/psd_check.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"

namespace lincov {
namespace {

using lincov::testing::ShippedScenario;

void ExpectFiniteAndPsd(const EngineResult& r, const std::string& what) {
  EXPECT_EQ(r.psd_warnings, 0) << what;
  for (const CorrectionRecord& c : r.corrections) {
    EXPECT_TRUE(std::isfinite(c.rms_kms)) << what;
    const PsdReport w = CheckCovariance(c.W_c4_after.matrix);
    const PsdReport p = CheckCovariance(c.P_after.matrix);
    EXPECT_TRUE(w.finite && p.finite) << what;
    EXPECT_GE(w.min_eigenvalue, -kPsdRelativeTolerance * w.max_eigenvalue) << what;
    EXPECT_GE(p.min_eigenvalue, -kPsdRelativeTolerance * p.max_eigenvalue) << what;
  }
}

// k_sigma from 1e-4 to 1e4 (injection errors from 8 m / 2 cm/s to 80 km / 190 m/s RMS): the
// linear recursion is scale-free in W0 but the Joseph update and (C4) must stay PSD while the
// injection and the observation noise differ by 8 orders of magnitude.
TEST(NumericalStress, KSigmaFromTenThousandthToTenThousand) {
  const LunarReturnScenario& s = ShippedScenario();
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  const FixedLandingSite fls(*s.table, s.t_perigee(), s.psi_p);
  for (double k : {1e-4, 1e-2, 1.0, 1e2, 1e4}) {
    CaseConfig cs = s.config.cases[3];  // 1b
    cs.k_sigma = k;
    for (const GuidanceLaw* law :
         {static_cast<const GuidanceLaw*>(&fta), static_cast<const GuidanceLaw*>(&fls)}) {
      const EngineResult r = RunLinearCovariance(MakeEngineSetup(s, cs, WUpdate::kC5), *law);
      ExpectFiniteAndPsd(r, "k_sigma " + std::to_string(k) + " " + law->id());
    }
  }
}

// 4000 observations (one every 43 s from 0.5 h to 48.5 h) and an observation sigma of 1e-3
// arcsec: P shrinks by many orders of magnitude, the regime where the standard form (C2) loses
// definiteness (covariance_events_test); the factored Joseph form must not.
TEST(NumericalStress, ThousandsOfObservationsAndTinyNoise) {
  const ScenarioConfig config = LoadScenarioConfig(
      "configs/mclean1966.yaml",
      {"schedule.observations=[{start_h: 0.5, step_h: 0.012, count: 4000, body: larger}]",
       "errors.observation_base_sigma_arcsec=0.001", "errors.observation_subtense_coeff=0"});
  const LunarReturnScenario s = BuildLunarReturn(config);
  ASSERT_EQ(s.measurements.size(), 4000u);
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  const FixedLandingSite fls(*s.table, s.t_perigee(), s.psi_p);
  for (const GuidanceLaw* law :
       {static_cast<const GuidanceLaw*>(&fta), static_cast<const GuidanceLaw*>(&fls)}) {
    const EngineResult r =
        RunLinearCovariance(MakeEngineSetup(s, config.cases[3], WUpdate::kC4), *law);
    ExpectFiniteAndPsd(r, std::string("4000 obs ") + law->id());
    // With perfect navigation the later corrections are only the mechanization errors' echo.
    EXPECT_LT(r.corrections.back().rms_kms, 1e-3) << law->id();
  }
}

// A correction scheduled 2 s before reference perigee: Phi2 of Phi(t_p, t) ~ 2 s I, the gains
// are ~1/(2 s). Either the law refuses (NumericalError naming the correction) or the numbers
// are finite: no NaN.
TEST(NumericalStress, CorrectionSecondsBeforePerigee) {
  const LunarReturnScenario& s = ShippedScenario();
  const FixedTimeOfArrival fta(*s.table, s.t_perigee());
  const FixedLandingSite fls(*s.table, s.t_perigee(), s.psi_p);
  for (const GuidanceLaw* law :
       {static_cast<const GuidanceLaw*>(&fta), static_cast<const GuidanceLaw*>(&fls)}) {
    EngineSetup setup = MakeEngineSetup(s, s.config.cases[3], WUpdate::kC4);
    Event e;
    e.t = s.t_perigee() - 2.0;
    e.t_h = s.HoursAfterTei(e.t);
    e.kind = EventKind::kCorrection;
    e.number = 4;
    setup.events.push_back(e);
    setup.t_end = s.t_perigee();
    // Phi(t, t_p) for a time that is not a node: build a table with that node.
    const transition::StmTable table(*s.dynamics.propagator, s.t_tei(), s.reference.tei_state, [&] {
      std::vector<double> n;
      for (const Event& ev : setup.events) n.push_back(ev.t);
      n.push_back(s.t_perigee());
      return n;
    }());
    setup.table = &table;
    const FixedTimeOfArrival fta2(table, s.t_perigee());
    const FixedLandingSite fls2(table, s.t_perigee(), s.psi_p);
    const GuidanceLaw& l2 = law->id() == "fta" ? static_cast<const GuidanceLaw&>(fta2)
                                               : static_cast<const GuidanceLaw&>(fls2);
    try {
      const EngineResult r = RunLinearCovariance(setup, l2);
      for (const CorrectionRecord& c : r.corrections) EXPECT_TRUE(std::isfinite(c.rms_kms));
    } catch (const NumericalError& err) {
      EXPECT_NE(std::string(err.what()).find("correction 4"), std::string::npos) << err.what();
    }
  }
}

}  // namespace
}  // namespace lincov
