#!/bin/bash
# The report of a sharded sweep's compact results, once every shard is
# compacted (docs/slurm.md). Submit after the array, depending on it with
# afterany (afterok never fires once a task has failed):
#
#   sbatch --dependency=afterany:$ARRAY_JOB --export=ALL,N=$N,SPEC=$SPEC scripts/slurm/report.sbatch
#
# `acrl status` is the gate: if a shard is not compacted, this job says
# which to resubmit and exits 3 without reporting.
#SBATCH --job-name=acrl-report
#SBATCH --cpus-per-task=4
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=logs/%x-%j.out
#SBATCH --open-mode=append
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
: "${SPEC:?export SPEC=the spec file}"
: "${N:?export N=the number of shards}"
NAME=$(basename "$SPEC" .toml)
ACRL=${ACRL:-acrl}
echo "report.sbatch: $("$ACRL" --version)"
if ! "$ACRL" status "sweeps/$NAME" --into "results/$NAME" --shards "$N" --spec "$SPEC"; then
  todo=$("$ACRL" status "sweeps/$NAME" --into "results/$NAME" --shards "$N" --spec "$SPEC" --array || true)
  echo "report.sbatch: not every shard is compacted; resubmit them, then this job:" >&2
  echo "  sbatch $todo --export=ALL,N=$N,SPEC=$SPEC scripts/slurm/sweep.sbatch" >&2
  exit 3
fi
# CONFIRM: the fresh runs per compared configuration (docs/reproduction: 30).
"$ACRL" report "results/$NAME" --confirm "${CONFIRM:-30}" --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --out "reports/$NAME"
