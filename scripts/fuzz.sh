#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ in build-san/ (clang, ASan + UBSan: the
# build make sanitize tests, scripts/sanitized_build.sh) and runs each for a
# bounded time, two at a time. Exits non-zero on any finding (crash, contract
# violation, leak, timeout, out-of-memory, UB), naming the target and the
# reproducer.
#
#   scripts/fuzz.sh [seconds per target]     (default 60)
#
# After make sanitize the build compiles nothing; on a fresh tree it compiles
# only what the fuzz targets link.
# Each target keeps the corpus it grows in build-san/fuzz-runs/<name>/corpus,
# so later runs start from there; the seeds are fuzz/corpus/<name>/.
# Reproduce a finding: build-san/fuzz/fuzz_<name> <reproducer>
set -euo pipefail
cd "$(dirname "$0")/.."

secs=${1:-60}
build=build-san  # scripts/sanitized_build.sh's
jobs=2  # the CI machine has 2 cores

scripts/sanitized_build.sh fuzzers

mapfile -t targets < <(find "$build/fuzz" -maxdepth 1 -type f -name 'fuzz_*' -perm -u+x -printf '%f\n' | sed 's/^fuzz_//' | sort)
if [ ${#targets[@]} -eq 0 ]; then
  echo "fuzz: no targets built in $build/fuzz" >&2
  exit 1
fi

# halt_on_error: the first finding stops the target; libFuzzer then writes the reproducer.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

run_one() {
  local name=$1 work="$build/fuzz-runs/$1"
  mkdir -p "$work/corpus" "$work/artifacts"
  rm -f "$work/artifacts/"*
  local rc=0
  TMPDIR="$work" nice "$build/fuzz/fuzz_$name" "$work/corpus" "fuzz/corpus/$name" \
    -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/" >"$work/log.txt" 2>&1 || rc=$?
  echo "$rc" >"$work/rc"
}

echo "fuzz: ${targets[*]}: ${secs} s each, $jobs at a time"
start=$(date +%s)
for t in "${targets[@]}"; do
  run_one "$t" &
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
done
wait

failed=0
for t in "${targets[@]}"; do
  work="$build/fuzz-runs/$t"
  rc=$(cat "$work/rc" 2>/dev/null || echo 1)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log.txt" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$work/log.txt" | tail -1 || true)
  if [ "$rc" = 0 ]; then
    printf 'fuzz: %-14s ok (%s runs, %s)\n' "$t" "${runs:-?}" "${cov:-cov: ?}"
  else
    failed=1
    repro=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$work/log.txt" | tail -1)
    [ -n "$repro" ] || repro=$(ls "$work/artifacts/"* 2>/dev/null | head -1 || true)
    echo "fuzz: FINDING in fuzz_$t (exit $rc)"
    echo "fuzz:   reproducer: ${repro:-none written, see the log}"
    echo "fuzz:   rerun:      $build/fuzz/fuzz_$t ${repro:-}"
    echo "fuzz:   log:        $work/log.txt; its end:"
    grep -v -E '^#[0-9]+' "$work/log.txt" | tail -n 40 | sed 's/^/    /'
  fi
done
echo "fuzz: done in $(( $(date +%s) - start )) s"
exit "$failed"
