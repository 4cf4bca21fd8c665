#pragma once
// The `lincov` command line (CLI11): run, trajectory, sweep, --help, --version.
//
//   lincov run CONFIG [-o DIR] [--format md,csv,tex,json] [--seed N] [--threads N]
//                     [--set KEY=VALUE]... [--json FILE] [--compare CONFIG2]
//   lincov trajectory CONFIG [--json FILE] [--oem FILE] [--oem-step S] [--set KEY=VALUE]...
//   lincov sweep CONFIG --vary KEY=LIST|START:STOP:STEP [--vary ...] [-o DIR] [--format ...]
//                       [--threads N] [--case ID] [--seed N] [--set KEY=VALUE]...
//
// Exit status: 0 ok; 2 bad input (ConfigError, a bad --vary, --format or option, an -o that is
// not a report directory, std::invalid_argument); 1 numerical failure (or a failure writing the
// report); 130 interrupted (SIGINT). Every failure prints one line on stderr, "lincov: ...".
//
// SIGINT: the handler only sets InterruptFlag(). While results are computed (no file is open
// then) the main thread polls the flag and exits with 130 within ~20 ms; while the report is
// written it is checked between files and the staged report is discarded. Reports are committed
// with reports::ReportDirectory at the very end, so the previous report is untouched.
#include <atomic>

#include "lincov/scenario/exit_status.h"

namespace lincov {

/// Set (only) by the SIGINT handler that InstallInterruptHandler() installs.
std::atomic<bool>& InterruptFlag();

/// Installs the SIGINT handler (sigaction, SA_RESTART).
void InstallInterruptHandler();

/// Parses argv, runs the subcommand, returns the exit status. Never throws.
int RunCli(int argc, char** argv);

}  // namespace lincov
