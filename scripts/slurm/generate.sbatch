#!/usr/bin/env bash
# One shard of `intentsim generate` as a task of a Slurm job array.
#
#   sbatch --array=1-N scripts/slurm/generate.sbatch OUT [generate options...]
#
# Task K of the array (K = 1..N, counted from the array's first index, so --array=0-(N-1) works
# too) writes shard K/N (`generate --shard` is 1-based) into its own folder OUT/shard-K-of-N:
# shards on different nodes never share a folder (generate removes the temporaries of processes
# it cannot see running, and a process on another node is one it cannot see). The shards'
# recordings are the same bytes as one machine's run of the same options; check the set with
# scripts/slurm/verify.sbatch (scripts/slurm/submit.sh submits both). The binary is $INTENTSIM,
# else `intentsim` on PATH, else build/apps/intentsim under the submit folder.
#SBATCH --job-name=intentsim-generate
#SBATCH --cpus-per-task=2
#SBATCH --output=intentsim-generate-%A_%a.out
set -euo pipefail

die() { echo "generate.sbatch: $*" >&2; exit 2; }
[ $# -ge 1 ] || die "usage: sbatch --array=1-N generate.sbatch OUT [generate options...]"
out=$1
shift
for v in SLURM_ARRAY_TASK_ID SLURM_ARRAY_TASK_COUNT SLURM_ARRAY_TASK_MIN; do
  [ -n "${!v:-}" ] || die "$v is not set; hint: submit with sbatch --array=1-N (a job array)"
done
step=${SLURM_ARRAY_TASK_STEP:-1}
offset=$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN))
n=$SLURM_ARRAY_TASK_COUNT
[ $((offset % step)) -eq 0 ] || die "task $SLURM_ARRAY_TASK_ID is not on the array's step $step"
k=$((offset / step + 1))
[ "$k" -ge 1 ] && [ "$k" -le "$n" ] ||
  die "task $SLURM_ARRAY_TASK_ID gives shard $k of $n; hint: use a range --array=A-B[:S], not a list"

bin=${INTENTSIM:-}
if [ -z "$bin" ]; then
  if command -v intentsim >/dev/null; then
    bin=intentsim
  else
    bin=${SLURM_SUBMIT_DIR:-.}/build/apps/intentsim
  fi
fi
dir="$out/shard-$k-of-$n"
mkdir -p "$dir"
echo "generate.sbatch: task $SLURM_ARRAY_TASK_ID on $(hostname): shard $k/$n into $dir"
exec "$bin" generate --out "$dir" --shard "$k/$n" --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
