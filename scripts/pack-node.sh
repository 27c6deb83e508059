#!/usr/bin/env bash
# The npm package of the node API (node/, name and version in node/package.json): builds the
# core for node and for pages (scripts/build-wasm.sh PROFILE node: release by default, as
# published; dev, the test profile, for the tests) and packs it into
# target/package/cosmo-lab-VERSION.tgz, whose path it prints. What goes in is node/package.json's
# `files` (plus its README and the licence): nothing of the browser app or the Rust sources.
# Usage: scripts/pack-node.sh [release|dev|built]   (built: pack node/pkg and node/web as an
# earlier `scripts/build-wasm.sh PROFILE node` left them, building nothing: the test command,
# whose browser build shares the wasm target folder while the package is packed)
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-release}" in
  built) [ -f node/pkg/cosmo_bg.wasm ] && [ -f node/web/cosmo_bg.wasm ] ||
           { echo "pack-node.sh: node/pkg or node/web is not built (scripts/build-wasm.sh dev node)" >&2; exit 2; } ;;
  *) bash scripts/build-wasm.sh "$1" node >&2 ;;
esac
cp LICENSE node/LICENSE
mkdir -p target/package
name=$(cd node && npm pack --pack-destination ../target/package --silent)
echo "target/package/$name"
