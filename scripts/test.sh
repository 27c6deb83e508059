#!/usr/bin/env bash
# Every test of CoSMO Lab. Installs what it needs on a machine with Rust and Node: the wasm32
# target and wasm-bindgen-cli at the version in Cargo.lock.
set -euo pipefail
cd "$(dirname "$0")/.."

rustup target add wasm32-unknown-unknown
wb=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
if ! wasm-bindgen-test-runner --version 2>/dev/null | grep -qx "wasm-bindgen-test-runner $wb"; then
  # --locked fails: the cli's lockfile pins a crate version the registry no longer has.
  # No default features: they only add TLS, and the test runner talks to localhost alone.
  cargo install wasm-bindgen-cli --version "$wb" --no-default-features
fi

cargo fmt --all -- --check
cargo clippy --all-targets -- -D warnings

# The wasm build through its JavaScript bindings, against the native CLI in the debug and the
# release profile, bit for bit.
cargo build --target wasm32-unknown-unknown --lib
wasm-bindgen --target nodejs --out-dir target/pkg-node target/wasm32-unknown-unknown/debug/cosmo.wasm
cargo build --bin cosmo
cargo build --release --bin cosmo
node scripts/wasm-vs-native.mjs target/pkg-node/cosmo.js target/debug/cosmo
node scripts/wasm-vs-native.mjs target/pkg-node/cosmo.js target/release/cosmo

cargo test
cargo test --target wasm32-unknown-unknown --test wasm

# The cluster job script on a real scheduler: a one-node Slurm cluster from Debian's packages,
# the tiny experiment as a two-task job array, the merged shards against the unsharded run.
bash scripts/cluster/slurm-test.sh
