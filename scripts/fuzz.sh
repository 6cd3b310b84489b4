#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan, in build-fuzz/) and runs each for a
# bounded time on a copy of its seed corpus (tests/fuzz/corpus/<target>/), then prints
# executions and crashes per target. Crash inputs land in build-fuzz/crashes/<target>/.
#   scripts/fuzz.sh [seconds per target, default 30] [target...]
# Exits 1 if any target crashed (or failed to run).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
shift || true
all_targets=(fuzz_messages fuzz_config fuzz_checkpoint fuzz_dataset fuzz_submit fuzz_udpm)
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "fuzz.sh: seconds per target must be a whole number >= 1, got '$seconds'" >&2
  echo "usage: scripts/fuzz.sh [seconds per target, default 30] [target...] (targets: ${all_targets[*]})" >&2
  exit 2
fi
targets=("$@")
for t in "${targets[@]}"; do
  if ! printf '%s\n' "${all_targets[@]}" | grep -qx -- "$t"; then
    echo "fuzz.sh: unknown target '$t' (valid: ${all_targets[*]})" >&2
    exit 2
  fi
done
if [ ${#targets[@]} -eq 0 ]; then targets=("${all_targets[@]}"); fi

export CCACHE_DIR="${CCACHE_DIR:-/work/.ccache}" CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD/..}"
build=build-fuzz
mkdir -p "$build"
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSGAD_FUZZ=ON \
  -DSGAD_BUILD_TESTS=OFF > "$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j2 --target "${targets[@]}" > "$build/build.log" 2>&1 || { tail -50 "$build/build.log"; exit 1; }

failed=0
printf '%-16s %8s %12s %8s %8s\n' target seconds executions exec/s crashes
for t in "${targets[@]}"; do
  work="$build/fuzz-work/$t"
  crashes="$build/crashes/$t"
  rm -rf "$work"
  mkdir -p "$work" "$crashes"
  if [ -d "tests/fuzz/corpus/$t" ]; then cp -r "tests/fuzz/corpus/$t/." "$work/"; fi
  log="$build/fuzz-$t.log"
  max_len=65536
  malloc_limit=()
  # Whole seed files. The file readers parse in an isolated child (common/isolate), where
  # libFuzzer's malloc limit would record the child's allocations as the target's own: the
  # child is bounded by the reader instead, the parent still by -rss_limit_mb.
  case "$t" in fuzz_checkpoint|fuzz_dataset) max_len=262144; malloc_limit=(-malloc_limit_mb=1048576) ;; esac
  # Leak checking stays on; HDF5's own global caches are not leaks of ours, so the
  # readers' targets run with the suppressions of tests/fuzz/lsan.supp.
  set +e
  LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    "$build/fuzz/$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 "${malloc_limit[@]}" -max_len="$max_len" \
      -print_final_stats=1 -artifact_prefix="$crashes/" "$work" > "$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  found=$(find "$crashes" -type f | wc -l)
  printf '%-16s %8s %12s %8s %8s\n' "$t" "$seconds" "${execs:-0}" "${rate:-0}" "$found"
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then
    failed=1
    echo "  $t: exit $rc; see $log and $crashes/" >&2
    grep -m3 -E 'ERROR: |runtime error|SUMMARY' "$log" >&2 || true
  fi
done
exit "$failed"
