#!/usr/bin/env bash
# Regenerates docs/media/ (README, "What the demo shows"): runs `intentsim demo` (the default
# seed and size, as scripts/demo.sh does) into OUT (default out/demo), copies its three clips
# clips/{early,late,miss}.mp4 and writes one frame of each as PNG, picked by its number in the
# clip (30 frames/s, the clip ends at the grasp): early 30 (2 s before the grasp), late 75 and
# miss 75 (0.5 s before). The demo is deterministic, so the files come out the same. Needs the
# Release tree build/ (scripts/build.sh) and the ffmpeg command (scripts/install-deps.sh).
#   scripts/demo-media.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/demo}
media=docs/media
build/apps/intentsim demo --out "$out" --force
mkdir -p "$media"
for clip in early:30 late:75 miss:75; do
  kind=${clip%%:*}
  frame=${clip##*:}
  cp "$out/clips/$kind.mp4" "$media/$kind.mp4"
  ffmpeg -v error -y -i "$media/$kind.mp4" -vf "select=eq(n\,$frame)" -frames:v 1 \
    -pred mixed "$media/$kind.png"
done
ls -l "$media"
