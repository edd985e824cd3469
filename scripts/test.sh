#!/usr/bin/env bash
# The README's test command: install the dependencies, build (Release, build/), run every test.
# CI (.ci/run) runs it with --sanitize --tsan.
#   --sanitize  then builds with AddressSanitizer + UndefinedBehaviorSanitizer into build-asan
#               (preset asan) and runs the suite there (without the long whole-episode motion
#               regressions, ScriptedEpisodeRegressionTest and RealismRegressionTest, and the
#               SIGKILL and second-demo file tests: CMakePresets.json), leak checks on, then
#               builds the libFuzzer targets (clang) into build-fuzz and fuzzes each one while
#               it finds new coverage (scripts/fuzz.sh: corpus and regression inputs first)
#   --tsan      then builds the threaded tests with ThreadSanitizer into build-tsan (preset tsan)
#               and runs them (Generate*Test, DemoCommandTest): generation with several threads,
#               interrupted and rerun, and demo, which also trains in parallel
# The sanitizer builds are -O1 -g1 with assertions on, without benchmarks (CMakePresets.json).
# Each stage's wall time is printed at the end. docs/reliability.md describes the fuzz targets
# and the sanitizer runs.
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=0
tsan=0
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    --tsan) tsan=1 ;;
    -h|--help) sed -n 2,15p "$0"; exit 0 ;;
    *) echo "test.sh: unknown option '$arg'; hint: --sanitize, --tsan or --help" >&2; exit 2 ;;
  esac
done

# stage NAME COMMAND...: runs COMMAND and records its wall time; the times so far are printed on
# exit, failed or not.
times=()
current=""
stage() {
  local name=$1 start=$SECONDS
  shift
  current=$name
  echo "test.sh: == $name"
  "$@"
  times+=("$(printf '%-34s %4d s' "$name" $((SECONDS - start)))")
  current=""
}
report() {
  local rc=$?
  echo "test.sh: stage wall times (load average now: $(cut -d' ' -f1-3 /proc/loadavg))"
  for t in "${times[@]}"; do echo "  $t"; done
  [ -n "$current" ] && echo "  $current: FAILED (exit $rc)"
  return $rc
}
trap report EXIT

# GCC 12's sanitizer runtimes cannot start when the kernel randomises mmap addresses with more
# than 28 bits ("unexpected memory mapping"); the sanitizer tests then run without randomisation.
san=()
if [ "$(cat /proc/sys/vm/mmap_rnd_bits 2>/dev/null || echo 0)" -gt 28 ]; then
  san=(setarch "$(uname -m)" -R)
fi

jobs=$(nproc)
stage "install dependencies" scripts/install-deps.sh
stage "build (Release, everything)" scripts/build.sh
stage "tests" ctest --test-dir build --output-on-failure -j "$jobs"
if [ "$sanitize" = 1 ]; then
  stage "ASan+UBSan configure" cmake --preset asan
  stage "ASan+UBSan build" cmake --build --preset asan -j "$jobs"
  # Leak checks on; tests/lsan.supp covers memory OSMesa and fontconfig keep until exit (the test
  # preset sets ASAN_OPTIONS, UBSAN_OPTIONS, LSAN_OPTIONS).
  stage "ASan+UBSan tests" "${san[@]}" ctest --preset asan -j "$jobs"
  stage "fuzz (build-fuzz; while new coverage)" scripts/fuzz.sh
fi
if [ "$tsan" = 1 ]; then
  stage "TSan configure" cmake --preset tsan
  stage "TSan build (threaded tests only)" cmake --build --preset tsan -j "$jobs"
  # tests/tsan.supp covers races inside OSMesa's own threads (the test preset sets TSAN_OPTIONS).
  stage "TSan tests (threaded)" "${san[@]}" ctest --preset tsan -j "$jobs"
fi
