#!/usr/bin/env bash
# Single-cue AUC profile of the synthetic MoGaze against the real one (docs/calibration.md).
# Builds `intentsim` into $BUILD_DIR (default build-cal2, Release) if needed, generates the
# recordings of the test participants 6 and 7 at the MoGaze-sized default of 148 actions each
# (5 recordings; they are the same recordings as in the whole data set, whose random streams
# depend only on the seed, participant and session; ~5 s on 2 cores), evaluates them and prints
# the synthetic AUC (object accuracy over the last 3 s, max 360) beside the paper's values, and
# writes the figures.
#   --seed N     data set seed (default 1)
#   --seeds LIST several seeds, e.g. "1 2 3 4": each seed's table, then their mean (the AUCs
#                move by a few points from seed to seed)
#   --actions N  actions per recording (default 148; 40 gives the shorter runs of steps 1-7)
#   --out DIR    work directory (default /tmp/intentsim-calibration); the data set, results.json
#                and plots/ go there (replaced on each run; with --seeds, one seedN/ per seed)
#   --threads N  generation threads (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/seeds.sh
seeds=(1)
actions=()
out=/tmp/intentsim-calibration
threads=2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seed) seeds=("$2"); shift 2 ;;
    --seeds) read -r -a seeds <<< "$2"; shift 2 ;;
    --actions) actions=(--actions "$2"); shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    -h|--help) sed -n 2,15p "$0"; exit 0 ;;
    *) echo "calibration.sh: unknown option '$1'; hint: --help" >&2; exit 2 ;;
  esac
done
check_seeds calibration.sh "${seeds[@]}"
bin="$(release_intentsim "$threads")"
rm -rf "$out"
mkdir -p "$out"
results=()
for s in "${seeds[@]}"; do
  dir="$out"
  [[ ${#seeds[@]} -gt 1 ]] && dir="$out/seed$s"
  mkdir -p "$dir"
  "$bin" generate --out "$dir/data" --participants 6,7 "${actions[@]}" --threads "$threads" \
    --seed "$s"
  # evaluate's progress goes to a log; its errors are printed when it fails.
  if ! "$bin" evaluate --data "$dir/data" --participants 6,7 --json "$dir/results.json" \
    --plots "$dir/plots" >/dev/null 2>"$dir/evaluate.log"; then
    cat "$dir/evaluate.log" >&2
    exit 1
  fi
  results+=("$s=$dir/results.json")
done
python3 - "${results[@]}" <<'PY'
import json, sys
# Petkovic et al., MoGaze test participants 6 and 7 (docs/calibration.md).
paper = {"gaze": 155, "cum_gaze": 103, "rhand_euc": 84, "rhand_ori": 83, "head_ori": 71}
runs = []
for arg in sys.argv[1:]:
    seed, path = arg.split("=", 1)
    runs.append((seed, json.load(open(path))["objects"]))

def table(title, results):
    print(f"{title}: AUC over the last 3 s (max 360, random 36)")
    print(f"{'cue':<14}{'synthetic':>10}{'paper':>8}{'ratio':>8}")
    for cue, ref in paper.items():
        auc = results[cue]["auc"]
        print(f"{cue:<14}{auc:>10.1f}{ref:>8}{auc / ref:>8.2f}")
    others = sorted(((v["auc"], k) for k, v in results.items() if k not in paper), reverse=True)
    auc, cue = others[0]
    print(f"{'best other: ' + cue:<14}  {auc:.1f} (paper: every other cue < 70)")

for seed, results in runs:
    table(f"seed {seed}", results)
if len(runs) > 1:
    mean = {cue: {"auc": sum(r[cue]["auc"] for _, r in runs) / len(runs)} for cue in runs[0][1]}
    table("mean of seeds " + " ".join(seed for seed, _ in runs), mean)
PY
echo "results and plots: $out"
