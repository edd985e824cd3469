#!/usr/bin/env bash
# Submits the N shards of a data set as a Slurm job array and, after them, the check of the set:
#
#   scripts/slurm/submit.sh OUT N [generate options...]   e.g. submit.sh /shared/set 8 --seed 3
#
# Prints the two job ids ("array JOBID verify JOBID"). The verify job runs when every shard has
# ended (afterany), so that a failed shard is reported by name rather than leaving it pending.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
[ $# -ge 2 ] || { echo "submit.sh: usage: submit.sh OUT N [generate options...]" >&2; exit 2; }
out=$1
n=$2
shift 2
array=$(sbatch --parsable --array="1-$n" "$here/generate.sbatch" "$out" "$@")
verify=$(sbatch --parsable --dependency="afterany:$array" "$here/verify.sbatch" "$out" "$n")
echo "array $array verify $verify"
