#!/usr/bin/env bash
# MoGaze-sized determinism check of `intentsim generate` (docs/reliability.md): the default data
# set (11 recordings, 148 actions each, 1,628 actions, about 2.5 GB) generated three times with one
# build — with 1 thread, with 2 threads, and as shards 1/3, 2/3 and 3/3 run at the same time into
# one folder (1 thread each) — and the SHA-256 of every file compared. Prints the wall time of each
# run and "identical" or the files that differ (exit 1). Each run's folder is removed once hashed,
# so about 3 GB of free space suffice. Not part of the test suite: it takes a minute or more (1.5
# min on 2 cores with the build up to date).
#   --actions N  actions per recording instead of the MoGaze-sized 148
#   --seed N     data set seed (default 1)
#   --work DIR   work directory (default /tmp/intentsim-determinism; replaced)
# Builds `intentsim` into $BUILD_DIR (default build, Release) if needed.
set -euo pipefail
cd "$(dirname "$0")/.."
actions=()
seed=1
work=/tmp/intentsim-determinism
while [[ $# -gt 0 ]]; do
  case "$1" in
    --actions) actions=(--actions "$2"); shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    -h|--help) sed -n 2,12p "$0"; exit 0 ;;
    *) echo "determinism.sh: unknown option '$1'; hint: --help" >&2; exit 2 ;;
  esac
done
build="${BUILD_DIR:-build}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target intentsim
bin="$(pwd)/$build/apps/intentsim"
rm -rf "$work"
mkdir -p "$work"

# Hashes every file of folder $1 into $work/$2.sha256 (names relative to the folder), then
# removes the folder.
hash_and_remove() {
  (cd "$1" && find . -type f | sort | xargs sha256sum) > "$work/$2.sha256"
  echo "determinism: $2: $(wc -l < "$work/$2.sha256") files, $(du -sh "$1" | cut -f1)"
  rm -rf "$1"
}

# Runs "$@", printing its wall time under name $1.
timed() {
  local name=$1 start end
  shift
  start=$(date +%s.%N)
  "$@"
  end=$(date +%s.%N)
  printf 'determinism: %s: %.0f s wall\n' "$name" "$(echo "$end - $start" | bc)"
}

generate() {
  "$bin" generate --seed "$seed" "${actions[@]}" "$@" >>"$work/generate.log" 2>&1
}

shards() {
  local pids=() k
  for k in 1 2 3; do
    generate --out "$work/shards" --threads 1 --shard "$k/3" &
    pids+=($!)
  done
  for k in "${pids[@]}"; do wait "$k"; done
}

timed threads-1 generate --out "$work/threads1" --threads 1
hash_and_remove "$work/threads1" threads1
timed threads-2 generate --out "$work/threads2" --threads 2
hash_and_remove "$work/threads2" threads2
timed shards-1/3+2/3+3/3 shards
hash_and_remove "$work/shards" shards

status=0
for run in threads2 shards; do
  if diff -u "$work/threads1.sha256" "$work/$run.sha256" > "$work/$run.diff"; then
    echo "determinism: $run identical to threads1 ($(wc -l < "$work/threads1.sha256") files)"
  else
    echo "determinism: $run differs from threads1:" >&2
    grep '^[-+][^-+]' "$work/$run.diff" >&2
    status=1
  fi
done
exit $status
