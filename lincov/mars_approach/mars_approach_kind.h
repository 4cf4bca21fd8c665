#pragma once
// The Mars approach (seed 003, Hamer & Johnson 1972) as a scenario of the one run path
// (lincov/scenario/scenario.h): kind "mars_approach", takes --seed (it replaces
// monte_carlo.seed), refuses --compare and --oem.
#include "lincov/scenario/scenario.h"

namespace lincov {

/// The Mars approach scenario (a process-wide instance).
const Scenario& MarsApproachKind();

}  // namespace lincov
