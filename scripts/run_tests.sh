#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, and runs the whole suite,
# then the suite again under AddressSanitizer + UndefinedBehaviorSanitizer, without the
# tests labelled slow (they train models first; under the sanitizers they take minutes).
# Network-namespace tests (label netns) and the single-node Slurm test (label slurm) need
# root; without it the Slurm test reports itself skipped. SGAD_SANITIZE_TESTS=0 skips the
# sanitizer pass; SGAD_SANITIZE_SLOW=1 includes the slow tests in it; SGAD_FUZZ_SECONDS
# sets the seconds each fuzz target runs at the end (default 30, 0 skips fuzzing).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install_deps.sh"
jobs=$(nproc)

cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$root/build" -j"$jobs"
ctest --test-dir "$root/build" -j"$jobs" --timeout 900 --output-on-failure

if [ "${SGAD_SANITIZE_TESTS:-1}" != 0 ]; then
  cmake -S "$root" -B "$root/build-asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSGAD_SANITIZE=ON
  cmake --build "$root/build-asan" -j"$jobs"
  # The Slurm cluster test (label slurm) runs in the Release pass only: it exercises the
  # submission and merge around daemons, not new in-process code.
  exclude=(-LE 'slow|slurm')
  if [ "${SGAD_SANITIZE_SLOW:-0}" = 1 ]; then exclude=(-LE slurm); fi
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir "$root/build-asan" -j"$jobs" --timeout 1800 --output-on-failure "${exclude[@]}"
fi
# Then every libFuzzer target for a bounded time (clang, ASan+UBSan, in build-fuzz/):
# SGAD_FUZZ_SECONDS per target, default 30; 0 skips it.
if [ "${SGAD_FUZZ_SECONDS:-30}" != 0 ]; then
  "$root/scripts/fuzz.sh" "${SGAD_FUZZ_SECONDS:-30}"
fi
echo "run_tests: all tests passed"
