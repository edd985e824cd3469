#!/usr/bin/env bash
# Wall time and peak RSS of `intentsim evaluate` and `intentsim train` on 1x, 10x, 100x ...
# MoGaze-sized data sets (docs/benchmarks.md, "Evaluate and train at scale").
#
# The 1x set is generated (`generate --seed S --threads 2`: 11 recordings, ~2.9 GB). An Mx set is
# M copies of it made of hard links: copy c (0-based) holds every recording pP_S of the 1x set
# as p(P+7c)_S, the same files under new participant numbers, so it takes no disk space (a real
# 100x set would be ~290 GB). evaluate and train read every recording of their split whatever
# its content, so their time and memory are those of distinct recordings of the same size; only
# the results (identical copies) are not those of a larger population. The files are read once
# before the runs, so every size reads from the page cache.
#
#   scripts/bench-scale.sh [--work DIR] [--bin PATH] [--sizes "1 10 100"] [--seed 11]
#                          [--threads 2] [--epochs 1] [--no-train] [--train-sizes "1 10"]
#                          [--keep]
#
# evaluate runs on every participant of the set (1-7 per copy), train (lstm-buff) on the
# training split 1,2,4,5 of every copy (at every size, or those of --train-sizes). One line per
# run: size, command, wall s, peak RSS MB, load average before. With size 1 it also runs
# evaluate with the other thread count (1 for 2, else 2) and compares the two JSON files (cmp).
# The work folder (default /tmp/intentsim-scale) is removed at the end unless --keep.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=/tmp/intentsim-scale
bin=$root/build/apps/intentsim
sizes="1 10 100"
seed=11
threads=2
epochs=1
train=1
train_sizes=
keep=0
while [ $# -gt 0 ]; do
  case $1 in
    --work) work=$2; shift 2 ;;
    --bin) bin=$(realpath "$2"); shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --epochs) epochs=$2; shift 2 ;;
    --no-train) train=0; shift ;;
    --train-sizes) train_sizes=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "bench-scale.sh: unknown option $1; see the header of $0" >&2; exit 2 ;;
  esac
done
[ -x "$bin" ] || { echo "bench-scale.sh: $bin not found; hint: scripts/build.sh" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "bench-scale.sh: /usr/bin/time not found (apt-get install time)" >&2; exit 1; }
mkdir -p "$work"
[ $keep -eq 1 ] || trap 'rm -rf "$work"' EXIT

echo "machine: nproc $(nproc), $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), commit $(git -C "$root" rev-parse --short HEAD)"
x1=$work/x1
if [ ! -f "$x1/manifest.json" ]; then
  echo "generating the 1x set into $x1 (seed $seed)"
  /usr/bin/time -f "generate: %e s wall, %M KB" "$bin" generate --out "$x1" --seed "$seed" \
    --threads 2 > /dev/null
fi
echo "1x set: $(ls "$x1"/*_human_data.hdf5 | wc -l) recordings, $(du -sh "$x1" | cut -f1)"
# generate writes around the page cache (O_DIRECT): read the set once so that every size is
# measured from the cache (the links of the larger sets are the same files).
cat "$x1"/*.hdf5 > /dev/null

# Participants P + 7c of copies c = 0..m-1, for participants listed in $2 (comma-separated).
participants() {
  local m=$1 base=$2 out="" c p
  for c in $(seq 0 $((m - 1))); do
    for p in ${base//,/ }; do out="$out,$((p + 7 * c))"; done
  done
  echo "${out#,}"
}

# One measured run: label, then the command.
measure() {
  local label=$1
  shift
  local load
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  /usr/bin/time -f "%e %M" -o "$work/time.txt" "$@" > "$work/out.txt" 2> "$work/err.txt" || {
    echo "bench-scale.sh: $label failed:" >&2
    tail -n 5 "$work/err.txt" >&2
    exit 1
  }
  read -r wall kb < "$work/time.txt"
  printf '| %s | %s s | %d MB | %s |\n' "$label" "$wall" $((kb / 1024)) "$load"
}

echo "| run | wall | peak RSS | load average before |"
echo "|---|---|---|---|"
for m in $sizes; do
  set_dir=$x1
  if [ "$m" -gt 1 ]; then
    set_dir=$work/x$m
    rm -rf "$set_dir"
    mkdir -p "$set_dir"
    cp "$x1/scene.xml" "$set_dir/"
    for c in $(seq 0 $((m - 1))); do
      for f in "$x1"/p*_*.hdf5; do
        name=$(basename "$f")
        p=${name#p}
        p=${p%%_*}
        ln "$f" "$set_dir/p$((p + 7 * c))_${name#p*_}"
      done
    done
  fi
  everyone=$(participants "$m" 1,2,3,4,5,6,7)
  measure "${m}x evaluate, $((11 * m)) recordings, --threads $threads" \
    "$bin" evaluate --data "$set_dir" --participants "$everyone" --threads "$threads" \
    --json "$work/e$m.json" --force
  if [ "$m" -eq 1 ]; then
    other=1
    [ "$threads" -eq 1 ] && other=2
    measure "1x evaluate, 11 recordings, --threads $other" \
      "$bin" evaluate --data "$set_dir" --participants "$everyone" --threads "$other" \
      --json "$work/e1-other.json" --force
    if cmp -s "$work/e1.json" "$work/e1-other.json"; then
      echo "(1x: the JSON of --threads $threads and --threads $other is byte-identical)"
    else
      echo "(1x: the JSON of --threads $threads and --threads $other DIFFERS)"
    fi
  fi
  if [ $train -eq 1 ] && { [ -z "$train_sizes" ] || [[ " $train_sizes " == *" $m "* ]]; }; then
    measure "${m}x train lstm-buff, $((5 * m)) recordings of 1,2,4,5, $epochs epoch(s), --threads $threads" \
      "$bin" train --data "$set_dir" --participants "$(participants "$m" 1,2,4,5)" \
      --epochs "$epochs" --threads "$threads" --out "$work/m$m.h5" --force
  fi
  if [ "$m" -gt 1 ]; then rm -rf "$set_dir"; fi
done
