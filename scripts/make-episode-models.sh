#!/usr/bin/env bash
# Regenerates the models the regression episodes use (scenes/episodes/models/*.h5): a synthetic
# MoGaze from the default generator, then lstm-buff and enhanced trained on participants 1, 2, 4, 5.
# Run it after changing the generator or the predictor, then rerun `intentsim check`.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${INTENTSIM:-build/apps/intentsim}
data=$(mktemp -d)
trap 'rm -rf "$data"' EXIT
"$bin" generate --out "$data" --actions 24 --seed 1 --threads "$(nproc)"
mkdir -p scenes/episodes/models
for variant in lstm-buff enhanced; do
  rm -f "scenes/episodes/models/$variant.h5"
  "$bin" train --data "$data" --participants 1,2,4,5 --variant "$variant" \
    --out "scenes/episodes/models/$variant.h5"
done
