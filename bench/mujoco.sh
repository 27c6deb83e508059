#!/usr/bin/env bash
# The MuJoCo check (on demand, not in CI): a venv with PyPI's mujoco and numpy, a release build of
# cosmo, then bench/mujoco_cross.py: both engines timed on the cross, and every shipped gait and
# default travelling wave played in MuJoCo from `cosmo export ROBOT --mjcf`. Extra arguments go to
# the script (--robot, --dt, --no-gaits, --no-timing, --refined, --repeats, --json, ...).
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/bench-venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q mujoco numpy
cargo build --release --bin cosmo
"$venv/bin/python" bench/mujoco_cross.py --cosmo target/release/cosmo "$@"
