#!/usr/bin/env bash
# The README's main command: installs dependencies, builds, runs the lunar-return scenario.
# Extra arguments are passed to `lincov run` (e.g. -o DIR, --set KEY=VALUE).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/bin/lincov run configs/mclean1966.yaml "$@"
