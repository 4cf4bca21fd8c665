#!/usr/bin/env bash
# Configures and builds lincov in build/ (Release).
#   bash scripts/build.sh [CMAKE_ARGS...]          everything: lincov, every test and benchmark
#   bash scripts/build.sh --main [CMAKE_ARGS...]   only the `lincov` program (scripts/main.sh):
#                                                  tests and benchmarks off, so GoogleTest and
#                                                  Google Benchmark need not be installed
# Extra arguments go to cmake's configure step. The options are passed explicitly each time, as
# CMake keeps them in build/CMakeCache.txt: a full build after a --main one builds the tests.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--main" ]; then
  shift
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLINCOV_BUILD_TESTS=OFF \
    -DLINCOV_BUILD_BENCH=OFF "$@" >/dev/null
  cmake --build build -j"$(nproc)" --target lincov
else
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLINCOV_BUILD_TESTS=ON \
    -DLINCOV_BUILD_BENCH=ON "$@" >/dev/null
  cmake --build build -j"$(nproc)"
fi
