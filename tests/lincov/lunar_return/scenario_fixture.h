#pragma once
// The shipped lunar-return scenario, built once per test program (targeting takes ~0.1 s).
#include "lincov/lunar_return/config_loader.h"
#include "lincov/lunar_return/lunar_return.h"

namespace lincov::testing {

inline const LunarReturnScenario& ShippedScenario() {
  static const LunarReturnScenario scenario =
      BuildLunarReturn(LoadScenarioConfig("configs/mclean1966.yaml"));
  return scenario;
}

}  // namespace lincov::testing
