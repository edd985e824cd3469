# Shared by scripts/calibration.sh and scripts/contacts.sh (sourced, not run).
# check_seeds NAME SEED...: exits 2 with NAME's message unless there is at least one seed and
# every seed is a number given once.
check_seeds() {
  local name="$1"
  shift
  [[ $# -gt 0 ]] || { echo "$name: --seeds needs at least one seed" >&2; exit 2; }
  local -A seen=()
  local s
  for s in "$@"; do
    [[ "$s" =~ ^[0-9]+$ ]] || { echo "$name: seed '$s' is not a number" >&2; exit 2; }
    [[ -z "${seen[$s]:-}" ]] || { echo "$name: seed $s given twice" >&2; exit 2; }
    seen[$s]=1
  done
}

# release_intentsim THREADS: builds `intentsim` (Release) into $BUILD_DIR (default build-cal2)
# and prints its path; fails when the build does.
release_intentsim() {
  local build="${BUILD_DIR:-build-cal2}"
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null || return 1
  cmake --build "$build" -j"$1" --target intentsim >&2 || return 1
  echo "$build/apps/intentsim"
}
