#!/usr/bin/env bash
# The README's main command: installs dependencies, builds, runs the lunar-return scenario.
# Extra arguments are passed to `lincov run` (e.g. -o DIR, --set KEY=VALUE).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
# The report directory report/ (open report/index.html); --compare adds the seed's revised
# schedule (configs/mclean1966_revised.yaml) as the schedule comparison table.
./build/bin/lincov run configs/mclean1966.yaml --compare configs/mclean1966_revised.yaml "$@"
