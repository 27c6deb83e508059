#!/usr/bin/env bash
# Builds the browser app and serves it: npm packages, the core as optimised WebAssembly (the
# wasm32 target and wasm-bindgen-cli are installed if missing), the static app in dist/, then a
# local server printing its URL. The app opens on the cross walking forward.
# Usage: scripts/serve.sh [PORT]   (default 4173)
set -euo pipefail
cd "$(dirname "$0")/.."
port=${1:-4173}
[ -d node_modules/vite ] || npm ci --no-audit --no-fund
bash scripts/build-wasm.sh release
npm run build
exec npx vite preview --config www/vite.config.mts --port "$port"
