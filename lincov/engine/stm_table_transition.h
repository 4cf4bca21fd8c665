#pragma once
// The 6-state engine's setup on the augmented engine: the reference's STM table as an
// AugmentedTransition with no error states (n = 6, no process noise), a three-angle observation
// (models::AngleMeasurement) as an AugmentedObservation, and a whole EngineSetup as an
// AugmentedSetup. With these the lunar return without error states runs on
// RunAugmentedCovariance and gives RunLinearCovariance's numbers with
// CorrectionMeasurement::kCorrelated (augmented_engine.h).
//
// Example:
//   const StmTableTransition transition(*setup.table);
//   const AugmentedResult r = RunAugmentedCovariance(FromEngineSetup(setup, transition), law);
#include <Eigen/Core>

#include "lincov/engine/augmented_engine.h"
#include "lincov/engine/engine.h"
#include "models/observation.h"
#include "transition/stm_table.h"

namespace lincov {

/// Phi(t2, t1) of a transition::StmTable (6x6, [r; v], km and km/s, the table's frame) for nodes
/// of the table. Holds a reference: the table must outlive it.
class StmTableTransition final : public AugmentedTransition {
 public:
  explicit StmTableTransition(const transition::StmTable& table) : table_(table) {}
  int size() const override { return 6; }
  /// The table's Phi(t2, t1); throws std::out_of_range if t1 or t2 is not a node.
  Eigen::MatrixXd Phi(double t2, double t1) const override { return table_.Phi(t2, t1); }
  const transition::StmTable& table() const { return table_; }

 private:
  const transition::StmTable& table_;
};

/// The observation of three angles m (seed 001 App. B) with no error states: H = m.H (3x6,
/// rad/km, rad/(km/s)), R_true = R_design = m.Q (3x3, rad^2), noise source "observation noise".
AugmentedObservation FromAngleMeasurement(const models::AngleMeasurement& m);

/// The AugmentedSetup of a 6-state EngineSetup: no error states, the filter's design = the truth,
/// one initial source "injection" = W0, the events, times, mechanization, S_M, w_update, label
/// and frame as given, and `transition` (which must wrap setup.table and outlive the result).
/// The augmented engine starts the estimate at the reference (X_hat = 0, so P0 = W0): a setup
/// with P0 != W0 (an estimate dispersed by W0 - P0, engine.h) has no counterpart and is refused.
/// @throws std::invalid_argument if P0 != W0 or `transition` does not wrap setup.table.
AugmentedSetup FromEngineSetup(const EngineSetup& setup, const StmTableTransition& transition);

}  // namespace lincov
