#include "lincov/engine/stm_table_transition.h"

#include <stdexcept>

namespace lincov {

AugmentedObservation FromAngleMeasurement(const models::AngleMeasurement& m) {
  AugmentedObservation o;
  o.H = m.H;
  o.R_true = m.Q;
  o.R_design = m.Q;
  return o;
}

AugmentedSetup FromEngineSetup(const EngineSetup& setup, const StmTableTransition& transition) {
  if (setup.table != &transition.table()) {
    throw std::invalid_argument("FromEngineSetup (" + setup.label +
                                "): the transition does not wrap the setup's STM table");
  }
  if (setup.P0 != setup.W0) {
    throw std::invalid_argument(
        "FromEngineSetup (" + setup.label +
        "): P0 differs from W0; the augmented engine starts the estimate at the reference, so "
        "its initial estimation error is the injection dispersion (P0 = W0)");
  }
  AugmentedSetup a;
  a.transition = &transition;
  a.model.initial.push_back({"injection", setup.W0});
  a.model.P0_design = setup.P0;
  a.events = setup.events;
  a.observations.reserve(setup.measurements.size());
  for (const models::AngleMeasurement& m : setup.measurements) {
    a.observations.push_back(FromAngleMeasurement(m));
  }
  a.t_start = setup.t_start;
  a.t_end = setup.t_end;
  a.mechanization_errors = setup.mechanization_errors;
  a.mechanization = setup.mechanization;
  a.S_M = setup.S_M;
  a.w_update = setup.w_update;
  a.label = setup.label;
  a.frame = setup.frame;
  return a;
}

}  // namespace lincov
