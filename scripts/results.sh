#!/usr/bin/env bash
# The failure experiments of docs/results.md at its reduced budget (method §9; the full budget of
# the experiment files takes days on this 2-core machine, see docs/results.md).
# Usage: scripts/results.sh [OUTDIR] [COSMO]   (default docs/results, target/release/cosmo)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/results}
cosmo=${2:-target/release/cosmo}
[ -x "$cosmo" ] || { cargo build --release --bin cosmo; cosmo=target/release/cosmo; }
mkdir -p "$out"
. scripts/reduced-budget.sh
budget=("${reduced_plans[@]}" "${reduced_learning[@]}")
for name in cross dog s-shape; do
  start=$(date +%s)
  "$cosmo" experiment "robots/experiments/$name.experiment" "${budget[@]}" \
    --out "$out/$name.json" --csv "$out/$name.csv" --svg "$out/$name.svg" 2> "$out/$name.log"
  echo "$name: $(( $(date +%s) - start )) s; $(tail -1 "$out/$name.log")"
done
