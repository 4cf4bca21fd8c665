#pragma once
// The circumlunar report's figures: the RMS corrections by point (linear and Monte Carlo) for
// each procedure, and procedure 3's corrections 4-6 against alpha0 (the geometry study).
#include <vector>

#include "reports/figure.h"

namespace lincov {

struct CircumlunarScenario;  // circumlunar.h
struct CircumlunarResults;   // circumlunar_report.h

std::vector<reports::Figure> CircumlunarFigures(const CircumlunarScenario& s,
                                                const CircumlunarResults& r);

}  // namespace lincov
