#!/usr/bin/env bash
# The one sanitized build that make sanitize and make fuzz (scripts/fuzz.sh)
# share: build-san/, clang, AddressSanitizer + UndefinedBehaviorSanitizer with
# libFuzzer's coverage instrumentation (-DAEROSTAB_SANITIZE=ON -DAEROSTAB_FUZZ=ON),
# the tests, no benchmarks. The fuzz targets need clang (libFuzzer), so the
# suite runs under clang's sanitizers too, and CI compiles the instrumented code
# once instead of twice (gcc for the suite, clang for the fuzz targets).
#
#   scripts/sanitized_build.sh [target ...]     (default: all)
#
# Configures build-san/ with the same options every time, so that the second of
# make sanitize / make fuzz re-runs cmake without changing a flag and nothing is
# recompiled, then builds the targets given: make sanitize all of them, make fuzz
# the target `fuzzers` (on a fresh tree, only what the fuzz targets link).
# -O1 -g1 (line tables: enough for the reports' stacks), as the sanitizers' docs
# suggest: gcc's ASan build of core took 104 s of CPU at -O1 -g1 against 242 s at
# RelWithDebInfo's -O2 -g, and the CI machine has two cores. JOBS (default: the
# number of cores) is the build's parallelism.
set -euo pipefail
cd "$(dirname "$0")/.."

build=build-san
opt="-O1 -g1 -DNDEBUG"
# CC/CXX only count when the directory is configured first; say so rather than
# let cmake keep another compiler.
if [ -f "$build/CMakeCache.txt" ] && ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++' "$build/CMakeCache.txt"; then
  echo "sanitized_build: $build/ is configured with another compiler than clang++; remove it (make clean)" >&2
  exit 1
fi
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja \
  -DAEROSTAB_SANITIZE=ON -DAEROSTAB_FUZZ=ON -DAEROSTAB_BUILD_TESTS=ON -DAEROSTAB_BUILD_BENCH=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$opt" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$opt"

targets=()
for t in "$@"; do targets+=(--target "$t"); done
nice cmake --build "$build" -j "${JOBS:-$(nproc)}" "${targets[@]}"
