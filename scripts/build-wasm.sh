#!/usr/bin/env bash
# Builds the core as WebAssembly: for the browser app into www/pkg (the build the page opens
# with, without the `planning` feature: smaller) and www/pkg-full (everything: loaded when the
# page first plans, recovers or runs an experiment), or for node into node/pkg (CommonJS, full,
# the headless API in node/) and node/web (the same build as an ES module for other people's
# pages: the npm package's `cosmo-lab/web` entry).
# Usage: scripts/build-wasm.sh [release|dev] [web|node]   (release: the wasm-release profile,
# small and fast, as `npm run build` ships; dev: the test profile, optimised dependencies,
# quick to build, the opening build over the full build's dependencies)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/wasm-tools.sh
profile=${1:-release}
case "$profile" in
  release) flags=(--profile wasm-release); dir=wasm-release; strip=(--remove-name-section --remove-producers-section); slim=() ;;
  dev)     flags=(); dir=debug; strip=(); slim=(--features snapshots) ;;
  *) echo "build-wasm.sh: profile must be release or dev, not '$profile'" >&2; exit 2 ;;
esac
# bind TARGET OUT: the last cargo build's wasm, bound for TARGET into OUT.
bind() {
  wasm-bindgen --target "$1" "${strip[@]}" --out-dir "$2" "target/wasm32-unknown-unknown/$dir/cosmo.wasm"
  echo "$2: $(du -h "$2/cosmo_bg.wasm" | cut -f1) wasm ($profile), $(gzip -9c "$2/cosmo_bg.wasm" | wc -c) bytes gzipped"
}
# build TARGET OUT [CARGO FLAGS...]: one cargo build, bound for TARGET into OUT.
build() {
  local target=$1 out=$2
  shift 2
  cargo build --target wasm32-unknown-unknown --lib "${flags[@]}" "$@"
  bind "$target" "$out"
}
case "${2:-web}" in
  # The opening build has no planning bindings; dev builds keep rapier's serde in it (`slim`),
  # so it reuses the dependencies the full build compiles (the same bindings, minutes less).
  web)  build web www/pkg --no-default-features "${slim[@]}"
        build web www/pkg-full ;;
  # The ES module's folder says it is one: the package around it is CommonJS.
  node) build nodejs node/pkg
        bind web node/web
        echo '{ "type": "module" }' > node/web/package.json ;;
  *) echo "build-wasm.sh: target must be web or node, not '$2'" >&2; exit 2 ;;
esac
