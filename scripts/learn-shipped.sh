#!/usr/bin/env bash
# Learn the shipped gaits again (robots/gaits/NAME.json) at the thesis budget: PSO, 20 particles
# × 200 iterations per primitive, seed 2016, every core. Prints each robot's wall time.
# Run it after any change to the simulator or the fitness; tests/gaits.rs says when one is due.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
for robot in ${ROBOTS:-cross dog caterpillar snake s-shape lizard}; do
  SECONDS=0
  ./target/release/cosmo learn "$robot" --seed 2016 --out "robots/gaits/$robot.json"
  echo "$robot: ${SECONDS} s"
done
