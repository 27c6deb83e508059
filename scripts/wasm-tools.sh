#!/usr/bin/env bash
# Installs what a WebAssembly build needs, if missing: the wasm32 target and wasm-bindgen-cli at
# exactly the wasm-bindgen version in Cargo.lock. Sourced by build-wasm.sh and test.sh.
set -euo pipefail
rustup target add wasm32-unknown-unknown >/dev/null 2>&1 || rustup target add wasm32-unknown-unknown
wb=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
if ! wasm-bindgen --version 2>/dev/null | grep -qx "wasm-bindgen $wb"; then
  # --locked fails: the cli's lockfile pins a crate version the registry no longer has.
  # No default features: they only add TLS, and the test runner talks to localhost alone.
  # (Not through test.sh's clippy wrapper: that is for our crate.)
  env -u RUSTC_WORKSPACE_WRAPPER -u CLIPPY_ARGS cargo install wasm-bindgen-cli --version "$wb" --no-default-features
fi
