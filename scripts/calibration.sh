#!/usr/bin/env bash
# Single-cue AUC profile of the synthetic MoGaze against the real one (docs/calibration.md).
# Builds `intentsim` into $BUILD_DIR (default build-cal2, Release) if needed, generates the
# recordings of the test participants 6 and 7 at the MoGaze-sized default of 148 actions each
# (5 recordings; they are the same recordings as in the whole data set, whose random streams
# depend only on the seed, participant and session; ~5 s on 2 cores), evaluates them and prints
# the synthetic AUC (object accuracy over the last 3 s, max 360) beside the paper's values, and
# writes the figures.
#   --seed N     data set seed (default 1)
#   --actions N  actions per recording (default 148; 40 gives the shorter runs of steps 1-7)
#   --out DIR    work directory (default /tmp/intentsim-calibration); the data set, results.json
#                and plots/ go there (replaced on each run)
#   --threads N  generation threads (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
seed=1
actions=()
out=/tmp/intentsim-calibration
threads=2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seed) seed="$2"; shift 2 ;;
    --actions) actions=(--actions "$2"); shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    -h|--help) sed -n 2,14p "$0"; exit 0 ;;
    *) echo "calibration.sh: unknown option '$1'; hint: --help" >&2; exit 2 ;;
  esac
done
build="${BUILD_DIR:-build-cal2}"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$threads" --target intentsim
bin="$build/apps/intentsim"
rm -rf "$out"
mkdir -p "$out"
"$bin" generate --out "$out/data" --participants 6,7 "${actions[@]}" --threads "$threads" \
  --seed "$seed"
"$bin" evaluate --data "$out/data" --participants 6,7 --json "$out/results.json" \
  --plots "$out/plots" 2>/dev/null >/dev/null
python3 - "$out/results.json" "$seed" <<'PY'
import json, sys
results = json.load(open(sys.argv[1]))["objects"]
# Petkovic et al., MoGaze test participants 6 and 7 (docs/calibration.md).
paper = {"gaze": 155, "cum_gaze": 103, "rhand_euc": 84, "rhand_ori": 83, "head_ori": 71}
print(f"seed {sys.argv[2]}: AUC over the last 3 s (max 360, random 36)")
print(f"{'cue':<14}{'synthetic':>10}{'paper':>8}{'ratio':>8}")
for cue, ref in paper.items():
    auc = results[cue]["auc"]
    print(f"{cue:<14}{auc:>10.1f}{ref:>8}{auc / ref:>8.2f}")
others = sorted(((v["auc"], k) for k, v in results.items() if k not in paper), reverse=True)
auc, cue = others[0]
print(f"{'best other: ' + cue:<14}  {auc:.1f} (paper: every other cue < 70)")
PY
echo "results: $out/results.json, plots: $out/plots"
