#include "lincov/engine/stm_table_transition.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "lincov/lunar_return/lunar_return_run.h"
#include "tests/lincov/lunar_return/scenario_fixture.h"

namespace lincov {
namespace {

using lincov::testing::ShippedScenario;

// The adapter is the table: the same Phi bits between any two nodes (either order), six states,
// no process noise. Fails for: Phi's arguments swapped (the symplectic inverse instead).
TEST(StmTableTransition, IsTheTable) {
  const LunarReturnScenario& s = ShippedScenario();
  const StmTableTransition tr(*s.table);
  EXPECT_EQ(tr.size(), 6);
  EXPECT_TRUE(tr.ProcessNoiseSources().empty());
  const std::vector<double>& t = s.table->times();
  for (std::size_t k = 0; k + 3 < t.size(); k += 3) {
    EXPECT_EQ(tr.Phi(t[k + 3], t[k]), Eigen::MatrixXd(s.table->Phi(t[k + 3], t[k])));
    EXPECT_EQ(tr.Phi(t[k], t[k + 3]), Eigen::MatrixXd(s.table->Phi(t[k], t[k + 3])));
  }
  EXPECT_EQ(tr.ProcessNoise(0, t[1], t[0], ModelValues::kTruth), Eigen::MatrixXd::Zero(6, 6));
}

// FromEngineSetup carries every field and makes the angles' H and Q the observations' H, R_true
// and R_design; it refuses a setup it cannot represent (P0 != W0) and a transition of another
// table, saying why.
TEST(StmTableTransition, FromEngineSetupCarriesTheSetup) {
  const LunarReturnScenario& s = ShippedScenario();
  const StmTableTransition tr(*s.table);
  EngineSetup six = MakeEngineSetup(s, s.config.cases.front(), WUpdate::kC5);
  const AugmentedSetup a = FromEngineSetup(six, tr);
  EXPECT_EQ(a.transition, &tr);
  EXPECT_TRUE(a.model.error_states.empty());
  ASSERT_EQ(a.model.initial.size(), 1u);
  EXPECT_EQ(a.model.initial[0].name, "injection");
  EXPECT_EQ(a.model.initial[0].covariance, Eigen::MatrixXd(six.W0));
  EXPECT_EQ(a.model.P0_design, Eigen::MatrixXd(six.P0));
  ASSERT_EQ(a.observations.size(), six.measurements.size());
  for (std::size_t k = 0; k < a.observations.size(); ++k) {
    EXPECT_EQ(a.observations[k].H, Eigen::MatrixXd(six.measurements[k].H));
    EXPECT_EQ(a.observations[k].R_true, Eigen::MatrixXd(six.measurements[k].Q));
    EXPECT_EQ(a.observations[k].R_design, Eigen::MatrixXd(six.measurements[k].Q));
    EXPECT_EQ(a.observations[k].noise_source, "observation noise");
  }
  EXPECT_EQ(a.events.size(), six.events.size());
  EXPECT_EQ(a.t_start, six.t_start);
  EXPECT_EQ(a.t_end, six.t_end);
  EXPECT_EQ(a.mechanization_errors, six.mechanization_errors);
  EXPECT_EQ(a.S_M, six.S_M);
  EXPECT_EQ(a.w_update, WUpdate::kC5);
  EXPECT_EQ(a.label, six.label);
  EXPECT_EQ(a.frame, six.frame);

  six.P0 *= 2.0;
  try {
    FromEngineSetup(six, tr);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("P0 differs from W0"), std::string::npos) << e.what();
  }
  six.P0 = six.W0;
  const transition::StmTable other = *s.table;
  const StmTableTransition other_tr(other);
  EXPECT_THROW(FromEngineSetup(six, other_tr), std::invalid_argument);
}

}  // namespace
}  // namespace lincov
