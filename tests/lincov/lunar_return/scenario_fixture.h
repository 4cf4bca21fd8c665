#pragma once
// The shipped lunar-return scenarios, built once per test program (targeting takes ~0.1 s).
#include "lincov/lunar_return/config_loader.h"
#include "lincov/lunar_return/lunar_return.h"

namespace lincov::testing {

inline const LunarReturnScenario& ShippedScenario() {
  static const LunarReturnScenario scenario =
      BuildLunarReturn(LoadScenarioConfig("configs/mclean1966.yaml"));
  return scenario;
}

/// The Apollo 11 splashdown site (configs/mclean1966_apollo11_site.yaml): the near-singular
/// geometry, correction 1 on the anti-site axis (issue 14).
inline const LunarReturnScenario& Apollo11SiteScenario() {
  static const LunarReturnScenario scenario =
      BuildLunarReturn(LoadScenarioConfig("configs/mclean1966_apollo11_site.yaml"));
  return scenario;
}

}  // namespace lincov::testing
