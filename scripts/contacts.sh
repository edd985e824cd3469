#!/usr/bin/env bash
# How deep the synthetic people go into the furniture over whole data sets
# (docs/synthetic-humans.md, contacts). Builds `intentsim` into $BUILD_DIR (default build-cal2,
# Release) unless --bin is given, generates the data set of each seed (the MoGaze-sized default:
# 11 recordings of 148 actions, ~8 s on 2 cores), checks every frame of every recording with
# `intentsim inspect PREFIX --contacts` and prints, per seed, the frames in which some link is
# deeper than 2 cm in the furniture and the deepest contact, then, over all seeds, such frames
# by the deepest link and piece of furniture of each.
#   --seed N            data set seed (default 1)
#   --seeds LIST        several seeds, e.g. "1 2 3"
#   --participants LIST participants to generate (default: all seven)
#   --actions N         actions per recording (default 148)
#   --out DIR           work directory (default /tmp/intentsim-contacts; replaced on each run):
#                       seedN/data and seedN/contacts/pP_S.json
#   --threads N         generation threads (default 2)
#   --bin PATH          an `intentsim` to use instead of building one
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
source "$here/scripts/seeds.sh"
seeds=(1)
extra=()
out=/tmp/intentsim-contacts
threads=2
bin=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seed|--seeds|--participants|--actions|--out|--threads|--bin)
      [[ $# -ge 2 ]] || { echo "contacts.sh: option '$1' needs a value; hint: --help" >&2; exit 2; } ;;
  esac
  case "$1" in
    --seed) seeds=("$2"); shift 2 ;;
    --seeds) read -r -a seeds <<< "$2"; shift 2 ;;
    --participants) extra+=(--participants "$2"); shift 2 ;;
    --actions) extra+=(--actions "$2"); shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    -h|--help) sed -n 2,16p "$0"; exit 0 ;;
    *) echo "contacts.sh: unknown option '$1'; hint: --help" >&2; exit 2 ;;
  esac
done
check_seeds contacts.sh "${seeds[@]}"
# Paths given relative to where the script was called from.
out="$(realpath -m "$out")"
[[ -z "$bin" ]] || bin="$(realpath -m "$bin")"
cd "$here"
[[ -n "$bin" ]] || bin="$(release_intentsim "$threads")"
[[ -x "$bin" ]] || { echo "contacts.sh: '$bin' is not an executable" >&2; exit 2; }
rm -rf "$out"
mkdir -p "$out"
for s in "${seeds[@]}"; do
  dir="$out/seed$s"
  mkdir -p "$dir/contacts"
  "$bin" generate --out "$dir/data" "${extra[@]}" --threads "$threads" --seed "$s" >/dev/null \
    2>"$dir/generate.log" || { cat "$dir/generate.log" >&2; exit 1; }
  found=0
  for human in "$dir"/data/*_human_data.hdf5; do
    [[ -e "$human" ]] || continue
    prefix="${human%_human_data.hdf5}"
    name="$(basename "$prefix")"
    "$bin" inspect "$prefix" --contacts --json >"$dir/contacts/$name.json"
    found=$((found + 1))
  done
  [[ $found -gt 0 ]] || { echo "contacts.sh: seed $s generated no recordings" >&2; exit 1; }
done
python3 - "$out" "${seeds[@]}" <<'PY'
import collections, glob, json, os, sys
out, seeds = sys.argv[1], sys.argv[2:]
pairs = collections.Counter()
for seed in seeds:
    frames_over, frames, deepest = 0, 0, None
    for path in sorted(glob.glob(os.path.join(out, f"seed{seed}", "contacts", "*.json"))):
        c = json.load(open(path))["contacts"]
        frames_over += c["frames_over_2cm"]
        frames += c["frames_checked"]
        d = c.get("deepest")
        if d and (deepest is None or d["depth_m"] > deepest[0]):
            deepest = (d["depth_m"], f'{d["link"]} in {d["body"]}, {os.path.basename(path)[:-5]} frame {d["frame"]}')
        for p in c["pairs"]:
            if p["frames_over_2cm"]:
                pairs[f'{p["link"]} in {p["body"]}'] += p["frames_over_2cm"]
    where = f"{100 * deepest[0]:.1f} cm ({deepest[1]})" if deepest else "none"
    print(f"seed {seed}: {frames_over} of {frames} frames deeper than 2 cm; deepest {where}")
if pairs:
    print("frames deeper than 2 cm by their deepest link and furniture, all seeds:")
    for pair, n in pairs.most_common(10):
        print(f"  {n:6d}  {pair}")
PY
