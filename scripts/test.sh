#!/usr/bin/env bash
# The README's test command: install the dependencies, build, run every test.
# With --sanitize, also builds with AddressSanitizer + UndefinedBehaviorSanitizer into
# build-asan and runs the suite there.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
if [ "${1:-}" = "--sanitize" ]; then
  BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo scripts/build.sh -DINTENTSIM_SANITIZE=ON \
    -DINTENTSIM_BUILD_BENCHMARKS=OFF
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -j "$(nproc)"
fi
