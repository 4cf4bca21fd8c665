#!/bin/sh
# Regenerates the numerical baselines under tests/data/baselines/ from the present build, for a
# change of the pinned numbers that is meant (tests/baseline.h). Review `git diff tests/data` and
# commit the files with the change that moved them, saying why.
#
#   scripts/update_baselines.sh [BUILD_DIR]      (default: build; run from anywhere)
#
# The pinned tests compare to 1e-8 relative; the measured targeting noise behind that choice is
# in tests/lincov/lunar_return/lunar_return_run_test.cc (DeterministicTablesMatchBaseline).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-build}
case "$build" in /*) ;; *) build="$root/$build" ;; esac
cd "$root"
LINCOV_UPDATE_BASELINES=1 "$build/tests/lincov_lunar_return_lunar_return_run_test" \
  --gtest_filter='*Baseline*'
git -C "$root" diff --stat -- tests/data/baselines || true
