#!/usr/bin/env bash
# Checks that the N shard folders of scripts/slurm/generate.sbatch hold the complete data set:
# every shard's manifest, the manifests agreeing, every recording complete in one of them
# (`intentsim generate --verify`). Non-zero exit, naming what is missing or differs, otherwise.
#
#   sbatch --dependency=afterany:JOBID scripts/slurm/verify.sbatch OUT N
#SBATCH --job-name=intentsim-verify
#SBATCH --cpus-per-task=1
#SBATCH --output=intentsim-verify-%j.out
set -euo pipefail

[ $# -eq 2 ] || { echo "verify.sbatch: usage: verify.sbatch OUT N" >&2; exit 2; }
out=$1
n=$2
bin=${INTENTSIM:-}
if [ -z "$bin" ]; then
  if command -v intentsim >/dev/null; then
    bin=intentsim
  else
    bin=${SLURM_SUBMIT_DIR:-.}/build/apps/intentsim
  fi
fi
dirs=()
for k in $(seq 1 "$n"); do dirs+=("$out/shard-$k-of-$n"); done
exec "$bin" generate --verify "${dirs[@]}"
