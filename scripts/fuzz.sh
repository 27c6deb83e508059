#!/usr/bin/env bash
# Fuzz every reader of outside input (robot, map and experiment files; gait, plan and results
# JSON) with cargo-fuzz (libFuzzer, nightly Rust), SECONDS per target (default 300), starting
# from the shipped files. A crash, a panic, a hang over 10 s or more than 2 GB stops the run
# and leaves the input in fuzz/artifacts/TARGET/. Not part of the test command (it needs
# nightly and minutes); tests/hostile.rs runs the same bodies on seeded mutations there.
# Usage: bash scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-300}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(robot map experiment gait_file plan_file results)

rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
command -v cargo-fuzz > /dev/null || cargo install cargo-fuzz

# Seeds: the shipped files, and a small plan written by this build.
seeds=fuzz/seeds
rm -rf "$seeds"
mkdir -p "$seeds"/{robot,map,experiment,gait_file,plan_file,results}
cp robots/*.robot "$seeds/robot/"
cp maps/*.map "$seeds/map/"
cp robots/experiments/*.experiment "$seeds/experiment/"
cp robots/gaits/*.json "$seeds/gait_file/"
cp docs/results/*.json "$seeds/results/"
for d in old-physics shards; do for f in docs/results/$d/*.json; do cp "$f" "$seeds/results/$d-$(basename "$f")"; done; done
cargo run --quiet --bin cosmo -- plan cross --iterations 3 --max-expansions 2 --seconds 1 \
  --out "$seeds/plan_file/cross.json" 2> /dev/null
cargo run --quiet --bin cosmo -- experiment robots/experiments/tiny.experiment --threads 1 \
  --out "$seeds/results/tiny.json" 2> /dev/null

mkdir -p fuzz/logs
for t in "${targets[@]}"; do
  mkdir -p "fuzz/corpus/$t"
  echo "== $t: $seconds s (log: fuzz/logs/$t.log)"
  status=0
  cargo +nightly fuzz run --sanitizer none --debug-assertions "$t" \
    "fuzz/corpus/$t" "$seeds/$t" -- \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=262144 \
    -print_final_stats=1 > "fuzz/logs/$t.log" 2>&1 || status=$?
  grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)|^Done [0-9]+ runs' \
    "fuzz/logs/$t.log" || true
  if [ "$status" -ne 0 ]; then
    tail -40 "fuzz/logs/$t.log" >&2
    echo "$t: status $status; the input that broke it is in fuzz/artifacts/$t/" >&2
    exit 1
  fi
done
