#pragma once
// The circumlunar scenario (seed 000, Levine 1963; configs/levine1963.yaml, `scenario:
// circumlunar`) behind the scenario interface of lincov/scenario/scenario.h:
//   Kind() "circumlunar";
//   Supports: --seed (replaces the config's monte_carlo.seed); refuses --compare and --oem
//     (BadRequest, exit 2);
//   Check(): loads and validates the config (ConfigError), computes nothing;
//   Run(): loads, targets the reference, runs the linear analyses and the whole-flight Monte
//     Carlo of every configured procedure (lincov/circumlunar/circumlunar_report.h) on
//     context.threads workers (the results do not depend on it), checking context.cancel between
//     stages and before each Monte Carlo sample (Interrupted), reporting each sample to
//     context.progress and to a bar on stderr when context.progress_bar. Not interruptible: the
//     reference's targeting at the start (transition::TargetCircumlunar, ~0.2 s, no cancel hook);
//     the flag is checked right after it.
// The output:
//   Summary(): "" (with a report directory, `lincov run` shows nothing on the terminal for this
//     scenario: the tables are in the report);
//   Json(): CircumlunarResultsJson;
//   Report(): the tables (CircumlunarTables), figures (CircumlunarFigures; optional: a machine
//     without gnuplot gets the report without them), results.json and an index.html of the
//     tables and figures.
#include "lincov/scenario/scenario.h"

namespace lincov {

/// The circumlunar scenario kind (a process-wide constant).
const Scenario& CircumlunarKind();

}  // namespace lincov
