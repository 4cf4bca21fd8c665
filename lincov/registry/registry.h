#pragma once
// Every scenario kind lincov knows, by its config's `scenario:` value. The command line and the
// Python module dispatch through here; nothing else lists the scenarios.
#include <string_view>
#include <vector>

#include "lincov/scenario/scenario.h"

namespace lincov {

/// The scenarios, in the order --help lists them.
const std::vector<const Scenario*>& AllScenarios();

/// The scenario of `kind`. @throws ConfigError naming the known kinds.
const Scenario& FindScenario(std::string_view kind, const std::string& config_path);

}  // namespace lincov
