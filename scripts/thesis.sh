#!/usr/bin/env bash
# The thesis's experiments at the thesis's budget (docs/results/thesis/README.md), as resumable
# steps: each keeps a checkpoint in docs/results/thesis and, run again with the same arguments
# after a kill, goes on from it to the results of one uninterrupted run.
#
#   scripts/thesis.sh healthy ROBOT         # the healthy runs of robots/experiments/ROBOT.experiment
#   scripts/thesis.sh initial ROBOT I/N R   # shard I/N of its cases, R runs each, with the healthy
#                                           # gaits and no re-learning (needs the healthy file;
#                                           # reuses the other shards' work from their checkpoints)
#   scripts/thesis.sh recover ROBOT I/N R   # the same with the full recovery (A5): re-learning at
#                                           # the file's budget (20 × 200, up to 3 rounds a phase);
#                                           # reuses every `initial` and `recover` checkpoint's work
#   scripts/thesis.sh merge ROBOT N [STEP]  # join the N shards of STEP (initial, the default, or
#                                           # recover; cosmo merge checks them)
#   scripts/thesis.sh reduced ROBOT         # the healthy runs of today's gaits at the reduced
#                                           # budget (scripts/reduced-budget.sh, into OUT/reduced)
#
# COSMO (default target/release/cosmo, built if missing) is the binary, THREADS (default 1) the
# threads of each step, OUT (default docs/results/thesis) the folder; steps run under nice so
# they yield to other work.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-docs/results/thesis}
mkdir -p "$out"
cosmo=${COSMO:-target/release/cosmo}
[ -n "${COSMO:-}" ] || [ -x "$cosmo" ] || cargo build --release --quiet --bin cosmo
threads=${THREADS:-1}
step=${1:?usage: thesis.sh healthy ROBOT | initial ROBOT I/N RUNS | recover ROBOT I/N RUNS | merge ROBOT N [STEP] | reduced ROBOT}
robot=${2:?usage: thesis.sh $step ROBOT ...}
exp=robots/experiments/$robot.experiment
case $step in
healthy)
  # Every run of the file (10), at the file's budget: 300 iterations, ≤ 10 expansions, 15 s.
  exec nice -n 19 "$cosmo" experiment "$exp" --healthy-only --threads "$threads" \
    --checkpoint "$out/$robot-healthy.checkpoint.json" \
    --out "$out/$robot-healthy.json" --csv "$out/$robot-healthy.csv" --svg "$out/$robot-healthy.svg"
  ;;
initial | recover)
  shard=${3:?usage: thesis.sh $step ROBOT I/N RUNS}
  runs=${4:?usage: thesis.sh $step ROBOT I/N RUNS}
  name="$robot-$step-${shard%/*}-of-${shard#*/}"
  # What the robot's other shards already did is reused where it is the same work: the
  # fix-joint and free-joint cases of one module set plan the same detached robot, and a
  # recovery's first plan is its run's plan in `initial`.
  memo=()
  sources=("$out/$robot"-initial-*-of-*.checkpoint.json)
  [ "$step" = recover ] && sources+=("$out/$robot"-recover-*-of-*.checkpoint.json)
  for c in "${sources[@]}"; do
    [ -e "$c" ] && [ "$c" != "$out/$name.checkpoint.json" ] && memo+=(--memo-from "$c")
  done
  # initial: the broken robot with the healthy gaits (what it has before any recovery), then
  # detached, again with the gaits it had: --rounds 0 re-learns nothing. recover: the file's
  # rounds. The healthy runs (the first RUNS of the healthy file's) are taken, not planned again.
  rounds=()
  [ "$step" = initial ] && rounds=(--rounds 0)
  exec nice -n 19 "$cosmo" experiment "$exp" --runs "$runs" "${rounds[@]}" --shard "$shard" \
    --healthy-from "$out/$robot-healthy.json" --threads "$threads" "${memo[@]}" \
    --checkpoint "$out/$name.checkpoint.json" --out "$out/$name.json"
  ;;
merge)
  count=${3:?usage: thesis.sh merge ROBOT N [initial|recover]}
  of=${4:-initial}
  parts=()
  for ((i = 0; i < count; i++)); do parts+=("$out/$robot-$of-$i-of-$count.json"); done
  exec "$cosmo" merge "${parts[@]}" \
    --out "$out/$robot-$of.json" --csv "$out/$robot-$of.csv" --svg "$out/$robot-$of.svg"
  ;;
reduced)
  # What the gaits alone changed: today's gaits planned at the budget the reduced-budget
  # findings (docs/results/ROBOT.json, older gaits) were planned at, 3 runs, the same seeds.
  mkdir -p "$out/reduced"
  . scripts/reduced-budget.sh
  exec nice -n 19 "$cosmo" experiment "$exp" --healthy-only "${reduced_plans[@]}" --threads "$threads" \
    --out "$out/reduced/$robot-healthy.json" --csv "$out/reduced/$robot-healthy.csv" \
    --svg "$out/reduced/$robot-healthy.svg"
  ;;
*)
  echo "thesis.sh: unknown step '$step' (healthy, initial, recover, merge or reduced)" >&2
  exit 2
  ;;
esac
