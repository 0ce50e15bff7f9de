#!/bin/bash
# One shard of a sweep per Slurm array task, kept as compact results
# (docs/slurm.md). Submit from the repository root (or give SPEC as an
# absolute path), naming the number of shards N once:
#
#   N=50 SPEC=specs/fig1-pendulum.toml
#   sbatch --array=0-$((N - 1)) --export=ALL,N=$N,SPEC=$SPEC scripts/slurm/sweep.sbatch
#
# A task that timed out, was cancelled or failed resumes from its journal
# when resubmitted: `acrl status sweeps/NAME --into results/NAME --array`
# prints the --array= list of exactly the shards still to do.
#SBATCH --job-name=acrl-sweep
#SBATCH --cpus-per-task=4
#SBATCH --mem=1G
#SBATCH --time=02:00:00
#SBATCH --output=logs/%x-%A_%a.out
#SBATCH --open-mode=append
#SBATCH --requeue
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
: "${SPEC:?export SPEC=the spec file (sbatch --export=ALL,N=...,SPEC=...)}"
: "${SLURM_ARRAY_TASK_ID:?submit as a job array (sbatch --array=0-$((${N:-1} - 1)))}"
# N from the submission; else from the array itself, when it is whole (a
# resubmitted subset, --array=3,7-9, does not say how many shards there are).
if [ -z "${N:-}" ]; then
  if [ "${SLURM_ARRAY_TASK_MIN:-}" = 0 ] &&
     [ "$((SLURM_ARRAY_TASK_MAX + 1))" = "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
    N=$SLURM_ARRAY_TASK_COUNT
  else
    echo "sweep.sbatch: export N (the number of shards): this array is not 0..N-1" >&2
    exit 2
  fi
fi
K=$SLURM_ARRAY_TASK_ID
NAME=$(basename "$SPEC" .toml)
ACRL=${ACRL:-acrl}
echo "sweep.sbatch: $("$ACRL" --version); shard $K/$N of $SPEC on $(hostname), attempt ${SLURM_RESTART_COUNT:-0}"
"$ACRL" sweep "$SPEC" --backend cpu --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$K/$N" --out "sweeps/$NAME"
"$ACRL" compact "sweeps/$NAME/shard-$K-of-$N" --into "results/$NAME"
