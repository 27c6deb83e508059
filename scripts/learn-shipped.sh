#!/usr/bin/env bash
# Learn the shipped gaits again (robots/gaits/NAME.json; ROBOTS="s-shape lizard" for some): PSO,
# seed 2016, every core, at the
# default physics with the convergence guard (docs/physics.md). The budget is PARTICLES ×
# ITERATIONS per primitive, default 12 × 20, the shipped files' (about 70 minutes for all six
# robots on two cores; the thesis's 20 × 200 would take about 20 hours here). The files say their
# budget in their learning record. Prints each robot's wall time.
# Run it after any change to the simulator or the fitness; tests/gaits.rs says when one is due.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin cosmo
for robot in ${ROBOTS:-cross dog s-shape caterpillar snake lizard}; do
  SECONDS=0
  ./target/release/cosmo learn "$robot" --seed 2016 --particles "${PARTICLES:-12}" \
    --iterations "${ITERATIONS:-20}" --out "robots/gaits/$robot.json"
  echo "$robot: ${SECONDS} s"
done
