#!/usr/bin/env bash
# Fuzzes the config loader and the `--set` parser (fuzz/config_loader_fuzzer.cc) for a bounded
# time: `bash scripts/fuzz.sh [SECONDS]` (default 60). Installs clang and its runtimes
# (scripts/setup_clang.sh) if missing, builds the fuzzer with libFuzzer, ASan and UBSan in
# build-fuzz/ (clang, sanitizers on the lincov libraries too), seeds the corpus from configs/,
# tests/data/bad/, fuzz/override_seeds.txt and fuzz/regressions/ (past crashes), runs, and
# prints the execution count.
# Exits non-zero on any crash, hang (an input over 10 s), leak, out-of-memory or sanitizer
# report; the reproducer is then in build-fuzz/fuzz-artifacts/ (rerun it with
# `build-fuzz/bin/config_loader_fuzzer FILE`). LINCOV_JOBS sets the build's parallelism.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
jobs="${LINCOV_JOBS:-$(nproc)}"

bash scripts/setup.sh --main  # the fuzzer needs no test packages
bash scripts/setup_clang.sh

# -O1 -g without NDEBUG: readable stacks, and assertions (Eigen's index checks) stay on.
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DLINCOV_BUILD_FUZZERS=ON -DLINCOV_SANITIZE=ON \
  -DLINCOV_BUILD_TESTS=OFF -DLINCOV_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz --target config_loader_fuzzer -j"$jobs"

# Seeds (read only) and the corpus libFuzzer grows (kept between local runs).
seeds=build-fuzz/fuzz-seeds
corpus=build-fuzz/fuzz-corpus
artifacts=build-fuzz/fuzz-artifacts
rm -rf "$seeds" "$artifacts"
mkdir -p "$seeds" "$corpus" "$artifacts"
cp configs/*.yaml tests/data/bad/*.yaml "$seeds"/
# Inputs that once broke an invariant: run first, so a regression fails at once, not by chance.
find fuzz/regressions -type f -exec cp {} "$seeds"/ \;
n=0
while IFS= read -r line; do
  [ -n "$line" ] || continue
  n=$((n + 1))
  printf '%s\n' "$line" >"$seeds/override_$n.txt"
done <fuzz/override_seeds.txt
echo "fuzz: $(find "$seeds" -type f | wc -l) seed inputs, ${seconds} s"

log=build-fuzz/fuzz.log
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
status=0
build-fuzz/bin/config_loader_fuzzer "$corpus" "$seeds" -dict=fuzz/config_loader.dict \
  -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" >"$log" 2>&1 || status=$?

execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | grep -o '[0-9]*$' || true)
final=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1 || true)
echo "fuzz: ${execs:-?} executions; ${final:-no final status line}"
echo "fuzz: corpus $(find "$corpus" -type f | wc -l) files in $corpus"
if [ "$status" -ne 0 ] || grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:' "$log"; then
  echo "fuzz: FAILED (exit status $status); log $log:"
  grep -vE '^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse|INITED)' "$log" | tail -80
  ls -l "$artifacts"
  exit 1
fi
echo "fuzz: no crash, hang, leak or sanitizer report"
