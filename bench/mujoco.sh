#!/usr/bin/env bash
# The MuJoCo comparison (on demand, not in CI): a venv with PyPI's mujoco, a release build of
# cosmo, then bench/mujoco_cross.py. Extra arguments go to the script (--repeats, --robot, ...).
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/bench-venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q mujoco numpy
cargo build --release --bin cosmo
"$venv/bin/python" bench/mujoco_cross.py --cosmo target/release/cosmo "$@"
