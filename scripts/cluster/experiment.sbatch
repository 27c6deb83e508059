#!/bin/bash
# A failure experiment as a Slurm job array: task I of N runs shard I/N.
#
#   sbatch --array=0-9 scripts/cluster/experiment.sbatch robots/experiments/cross.experiment results/cross
#   # when every task is done:
#   cosmo merge results/cross/shard-*.json --out results/cross.json --csv results/cross.csv --svg results/cross.svg
#
# Arguments: the experiment file, the output folder. COSMO (default: cosmo on PATH, else
# target/release/cosmo) is the binary; THREADS (default: the CPUs Slurm gave the task) the
# threads of each task. Each task keeps a checkpoint beside its shard: a task that was killed
# (its time limit, a preemption, a failed node) resumes where it stopped when it runs again
# (requeued, or submitted again), with the results of one uninterrupted run. HEALTHY, if set,
# names results holding the experiment's healthy runs (`cosmo experiment FILE --healthy-only`,
# run once before the array): the tasks take them from there instead of each planning them.
# MEMO, if set, lists checkpoints (separated by spaces) whose plans and re-learnings the tasks
# reuse wherever the inputs are the same, with the same results: an earlier array's, such as
# the same cases' runs without re-learning (`--rounds 0`), whose plans are each run's first.
#SBATCH --job-name=cosmo-experiment
#SBATCH --requeue
#SBATCH --cpus-per-task=2
#SBATCH --output=cosmo-experiment-%A_%a.log
set -euo pipefail
experiment=${1:?usage: sbatch --array=0-N experiment.sbatch EXPERIMENT OUTDIR}
outdir=${2:?usage: sbatch --array=0-N experiment.sbatch EXPERIMENT OUTDIR}
cosmo=${COSMO:-$(command -v cosmo || echo target/release/cosmo)}
index=${SLURM_ARRAY_TASK_ID:?not a Slurm array task}
count=${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task}
mkdir -p "$outdir"
healthy=()
[ -n "${HEALTHY:-}" ] && healthy=(--healthy-from "$HEALTHY")
memo=()
for c in ${MEMO:-}; do memo+=(--memo-from "$c"); done
exec "$cosmo" experiment "$experiment" --shard "$index/$count" "${healthy[@]}" "${memo[@]}" \
  --threads "${THREADS:-${SLURM_CPUS_PER_TASK:-1}}" \
  --checkpoint "$outdir/checkpoint-$index.json" --out "$outdir/shard-$index.json"
