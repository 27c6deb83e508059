#!/usr/bin/env bash
# The thesis's experiments at the thesis's budget (docs/results/thesis/README.md), as resumable
# steps: each keeps a checkpoint in docs/results/thesis and, run again with the same arguments
# after a kill, goes on from it to the results of one uninterrupted run.
#
#   scripts/thesis.sh healthy ROBOT         # the healthy runs of robots/experiments/ROBOT.experiment
#   scripts/thesis.sh initial ROBOT I/N R   # shard I/N of its cases, R runs each, with the healthy
#                                           # gaits and no re-learning (needs the healthy file;
#                                           # reuses the other shards' work from their checkpoints)
#   scripts/thesis.sh merge ROBOT N         # join the N shards of `initial` (cosmo merge checks them)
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
step=${1:?usage: thesis.sh healthy ROBOT | initial ROBOT I/N RUNS | merge ROBOT N | reduced ROBOT}
robot=${2:?usage: thesis.sh $step ROBOT ...}
exp=robots/experiments/$robot.experiment
case $step in
healthy)
  # Every run of the file (10), at the file's budget: 300 iterations, ≤ 10 expansions, 15 s.
  exec nice -n 19 "$cosmo" experiment "$exp" --healthy-only --threads "$threads" \
    --checkpoint "$out/$robot-healthy.checkpoint.json" \
    --out "$out/$robot-healthy.json" --csv "$out/$robot-healthy.csv" --svg "$out/$robot-healthy.svg"
  ;;
initial)
  shard=${3:?usage: thesis.sh initial ROBOT I/N RUNS}
  runs=${4:?usage: thesis.sh initial ROBOT I/N RUNS}
  name="$robot-initial-${shard%/*}-of-${shard#*/}"
  # What the other shards of the robot already did is reused where it is the same work (the
  # fix-joint and free-joint cases of one module set plan the same detached robot).
  memo=()
  for c in "$out/$robot"-initial-*-of-*.checkpoint.json; do
    [ -e "$c" ] && [ "$c" != "$out/$name.checkpoint.json" ] && memo+=(--memo-from "$c")
  done
  # The broken robot with the healthy gaits (what it has before any recovery), then detached,
  # again with the gaits it had: --rounds 0 re-learns nothing. The healthy runs (the first RUNS
  # of the healthy file's) are taken, not planned again.
  exec nice -n 19 "$cosmo" experiment "$exp" --runs "$runs" --rounds 0 --shard "$shard" \
    --healthy-from "$out/$robot-healthy.json" --threads "$threads" "${memo[@]}" \
    --checkpoint "$out/$name.checkpoint.json" --out "$out/$name.json"
  ;;
merge)
  count=${3:?usage: thesis.sh merge ROBOT N}
  parts=()
  for ((i = 0; i < count; i++)); do parts+=("$out/$robot-initial-$i-of-$count.json"); done
  exec "$cosmo" merge "${parts[@]}" \
    --out "$out/$robot-initial.json" --csv "$out/$robot-initial.csv" --svg "$out/$robot-initial.svg"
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
  echo "thesis.sh: unknown step '$step' (healthy, initial, merge or reduced)" >&2
  exit 2
  ;;
esac
