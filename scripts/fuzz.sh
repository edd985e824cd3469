#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, -O2 -g1, the libraries without tests; the
# renderer only because cli_fuzz links the command's objects, none runs it) into build-fuzz (or
# $INTENTSIM_FUZZ_BUILD) and fuzzes each one.
#   scripts/fuzz.sh                 rounds of 200 inputs (seeds 1, 2, ...) while a round still
#                                   finds new coverage, at most --rounds (default 4) per target
#   scripts/fuzz.sh --seconds N [TARGET...]   one run of N seconds per target
# Each target starts from its corpus tests/fuzz/corpus/<target>/ (with the dictionary
# tests/fuzz/<target>.dict when there is one) and first replays every file in
# tests/fuzz/regressions/<target>/ (inputs that once failed). New inputs go to a scratch copy.
# `scripts/test.sh --sanitize` (CI) runs it. docs/reliability.md lists the targets.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=200
rounds=4
seconds=""
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    -h|--help) sed -n 2,10p "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option '$1'; hint: --help" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
if [ ${#targets[@]} -eq 0 ]; then
  for f in tests/fuzz/*_fuzz.cc; do targets+=("$(basename "$f" .cc)"); done
fi
build=${INTENTSIM_FUZZ_BUILD:-build-fuzz}
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1" -DINTENTSIM_FUZZ=ON -DINTENTSIM_BUILD_TESTS=OFF \
  -DINTENTSIM_BUILD_PYTHON=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp
for t in "${targets[@]}"; do
  bin=$build/tests/fuzz/$t
  scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' EXIT
  mkdir -p "tests/fuzz/corpus/$t"
  cp -r "tests/fuzz/corpus/$t/." "$scratch/" 2>/dev/null || true
  if [ -d "tests/fuzz/regressions/$t" ] && [ -n "$(ls -A "tests/fuzz/regressions/$t")" ]; then
    echo "fuzz: $t replays $(ls "tests/fuzz/regressions/$t" | wc -l) regression inputs"
    "$bin" "tests/fuzz/regressions/$t"/* >/dev/null 2>&1 ||
      { echo "fuzz: $t fails on a regression input" >&2; exit 1; }
  fi
  extra=()
  [ -f "tests/fuzz/$t.dict" ] && extra+=(-dict="tests/fuzz/$t.dict")
  # Scene files are larger than the structured inputs of the HDF5 targets.
  case "$t" in scene_fuzz) extra+=(-max_len=16384) ;; *) extra+=(-max_len=4096) ;; esac
  log=$build/$t.log
  if [ -n "$seconds" ]; then
    plan=("-max_total_time=$seconds")
    round_count=1
  else
    round_count=$rounds
  fi
  found=0
  for ((round = 1; round <= round_count; round++)); do
    [ -z "$seconds" ] && plan=("-runs=$runs" "-seed=$round")
    if ! "$bin" "${plan[@]}" "${extra[@]}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=0 \
         -artifact_prefix="$build/$t-" "$scratch" > "$log" 2>&1; then
      echo "fuzz: $t found a failure; see $log and $build/$t-*" >&2
      tail -40 "$log" >&2
      exit 1
    fi
    new=$(grep -c $'\tNEW ' "$log" || true)
    found=$((found + new))
    # A round that adds no coverage ends the target's fuzzing.
    [ "$new" -eq 0 ] && break
  done
  echo "fuzz: $t: $((round > round_count ? round_count : round)) round(s), $found inputs with new coverage"
  rm -rf "$scratch"
  trap - EXIT
done
echo "fuzz: ${#targets[@]} targets passed"
