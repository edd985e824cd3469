#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) into build-fuzz and runs each one.
#   scripts/fuzz.sh            short run: a fixed number of inputs per target, fixed seed
#   scripts/fuzz.sh --seconds N [TARGET...]   a longer run of N seconds per target
# Each target starts from its corpus tests/fuzz/corpus/<target>/ (with the dictionary
# tests/fuzz/<target>.dict when there is one) and replays every file in
# tests/fuzz/regressions/<target>/ (inputs that once crashed). New inputs go to a scratch copy.
# docs/reliability.md lists the targets and what each varies.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=400
seconds=""
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DINTENTSIM_FUZZ=ON -DINTENTSIM_BUILD_TESTS=OFF -DINTENTSIM_BUILD_RENDER=OFF >/dev/null
if [ ${#targets[@]} -eq 0 ]; then
  for f in tests/fuzz/*_fuzz.cc; do targets+=("$(basename "$f" .cc)"); done
fi
cmake --build build-fuzz -j "$(nproc)" --target "${targets[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
for t in "${targets[@]}"; do
  scratch=$(mktemp -d)
  mkdir -p "tests/fuzz/corpus/$t"
  cp -r "tests/fuzz/corpus/$t/." "$scratch/" 2>/dev/null || true
  if [ -d "tests/fuzz/regressions/$t" ] && [ -n "$(ls -A "tests/fuzz/regressions/$t")" ]; then
    echo "fuzz: $t replays $(ls "tests/fuzz/regressions/$t" | wc -l) regression inputs"
    "build-fuzz/tests/fuzz/$t" "tests/fuzz/regressions/$t"/* >/dev/null 2>&1 ||
      { echo "fuzz: $t fails on a regression input" >&2; rm -rf "$scratch"; exit 1; }
  fi
  if [ -n "$seconds" ]; then
    limit=(-max_total_time="$seconds")
  else
    limit=(-runs="$runs" -seed=1)
  fi
  extra=()
  [ -f "tests/fuzz/$t.dict" ] && extra+=(-dict="tests/fuzz/$t.dict")
  # Scene files are larger than the structured inputs of the HDF5 targets.
  case "$t" in scene_fuzz) extra+=(-max_len=16384) ;; *) extra+=(-max_len=4096) ;; esac
  echo "fuzz: $t (${limit[*]})"
  if ! "build-fuzz/tests/fuzz/$t" "${limit[@]}" "${extra[@]}" -timeout=10 -rss_limit_mb=2048 \
       -print_final_stats=0 \
       -artifact_prefix="build-fuzz/$t-" "$scratch" > "build-fuzz/$t.log" 2>&1; then
    echo "fuzz: $t found a failure; see build-fuzz/$t.log and build-fuzz/$t-*" >&2
    tail -40 "build-fuzz/$t.log" >&2
    rm -rf "$scratch"
    exit 1
  fi
  rm -rf "$scratch"
done
echo "fuzz: ${#targets[@]} targets passed"
