#!/usr/bin/env bash
# The README's main command: installs what `lincov` needs (no test packages), builds only the
# `lincov` program, runs the lunar-return scenario. Extra arguments are passed to `lincov run`
# (e.g. -o DIR, --set KEY=VALUE). scripts/test.sh installs and builds everything.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --main
bash scripts/build.sh --main
# The report directory report/ (open report/index.html); --compare adds the seed's revised
# schedule (configs/mclean1966_revised.yaml) as the schedule comparison table.
./build/bin/lincov run configs/mclean1966.yaml --compare configs/mclean1966_revised.yaml "$@"
