#!/usr/bin/env bash
# The README's test command: install the dependencies, build, run every test, then a short run of
# every libFuzzer target (scripts/fuzz.sh: a fixed number of inputs from the checked-in corpus with
# a fixed seed, plus the regression inputs).
#   --sanitize  also builds with AddressSanitizer + UndefinedBehaviorSanitizer into build-asan and
#               runs the whole suite there
#   --tsan      also builds with ThreadSanitizer into build-tsan and runs the threaded tests there
#               (generation with several threads, and the demo command that generates)
# docs/reliability.md describes the fuzz targets and the sanitizer runs.
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=0
tsan=0
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    --tsan) tsan=1 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) echo "test.sh: unknown option '$arg'; hint: --sanitize, --tsan or --help" >&2; exit 2 ;;
  esac
done
scripts/install-deps.sh
scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
scripts/fuzz.sh
if [ "$sanitize" = 1 ]; then
  BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo scripts/build.sh -DINTENTSIM_SANITIZE=ON \
    -DINTENTSIM_BUILD_BENCHMARKS=OFF
  # The suppressions cover memory OSMesa and fontconfig keep until exit (tests/lsan.supp).
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp" \
    ctest --test-dir build-asan --output-on-failure -j "$(nproc)"
fi
if [ "$tsan" = 1 ]; then
  BUILD_DIR=build-tsan BUILD_TYPE=RelWithDebInfo scripts/build.sh -DINTENTSIM_TSAN=ON \
    -DINTENTSIM_BUILD_BENCHMARKS=OFF
  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
    ctest --test-dir build-tsan --output-on-failure -j "$(nproc)" -R 'GenerateTest|DemoCommandTest'
fi
