#!/usr/bin/env bash
# Every test of CoSMO Lab. Installs what it needs on a machine with Rust and Node: the wasm32
# target and wasm-bindgen-cli at the version in Cargo.lock, the npm packages. The browser tests
# drive Chromium at /usr/bin/chromium (Debian's; .ci/run installs it), or $CHROMIUM.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each step says when it starts, in minutes and seconds since this script did (where the time goes).
phase() { printf '[test.sh %d:%02d] %s\n' $((SECONDS / 60)) $((SECONDS % 60)) "$*" >&2; }

# wasm-bindgen-cli takes minutes to build on a fresh machine: it builds in the background while
# the npm packages install and the native checks and the first wasm build run, and is waited for
# before its first use.
mkdir -p target
rustup target add wasm32-unknown-unknown >/dev/null 2>&1 || rustup target add wasm32-unknown-unknown
# What runs in the background (killed if this script stops early).
background=()
trap 'for p in "${background[@]}"; do pkill -P "$p" 2>/dev/null || true; done' EXIT
bash scripts/wasm-tools.sh > target/wasm-tools.log 2>&1 &
tools=$!
background+=("$tools")
# The npm packages and Chromium install beside the builds too (nearly a minute of download and
# unpacking on a fresh machine): nothing before the node tests needs them.
phase "npm packages and Chromium, in the background"
(
  npm ci --no-audit --no-fund
  if [ -z "${CHROMIUM:-}" ] && [ ! -x /usr/bin/chromium ]; then
    # Debian's Chromium: a test tool's own browser download does not work on our machines.
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y chromium || { apt-get update && apt-get install -y chromium; }
  fi
) > target/npm.log 2>&1 &
npm_install=$!
background+=("$npm_install")

phase "format"
cargo fmt --all -- --check
# Clippy's lints, with warnings as errors, run inside every build of our crate below (native:
# lib, CLI, unit and integration tests, the targets `cargo clippy --all-targets` lints; and the
# wasm builds too): clippy-driver wraps the compiler for the workspace's crates, as `cargo clippy`
# itself does for its check, so the dependencies are not type-checked a second time (about two
# minutes from a clean clone). CLIPPY_ARGS is how cargo-clippy hands clippy-driver its arguments.
export RUSTC_WORKSPACE_WRAPPER="$(rustup which clippy-driver)"
export CLIPPY_ARGS="-D__CLIPPY_HACKERY__warnings__CLIPPY_HACKERY__"

# The wasm build through its JavaScript bindings, against the native CLI, bit for bit. (The
# release profile only optimises our own crate further: Rust keeps IEEE float semantics at every
# optimisation level and the dependencies, rapier among them, are built at opt-level 3 in both
# profiles. `node scripts/wasm-vs-native.mjs target/pkg-node/cosmo.js target/release/cosmo`
# checks a release build by hand; a release build would add a third of this run.)
phase "wasm build"
cargo build --target wasm32-unknown-unknown --lib
# The browser's opening build as shipped (no planning, no snapshots) compiles; the tests below
# run it over the full build's dependencies (scripts/build-wasm.sh dev).
phase "wasm opening build check"
cargo check --target wasm32-unknown-unknown --lib --no-default-features
phase "waiting for wasm-bindgen-cli"
wait "$tools" || { cat target/wasm-tools.log; exit 1; }
source scripts/wasm-tools.sh
wasm-bindgen --target nodejs --out-dir target/pkg-node target/wasm32-unknown-unknown/debug/cosmo.wasm
phase "native CLI"
cargo build --bin cosmo
node scripts/wasm-vs-native.mjs target/pkg-node/cosmo.js target/debug/cosmo

# The native tests: built by cargo, then run straight from their binaries (as `cargo test`
# runs them, from the repository's root) in the background, with the cluster test beside
# them, while cargo goes on to the wasm builds below: cargo's lock would keep the two apart,
# and each alone leaves a core idle (a test binary's last slow tests, our crate's compiles).
phase "cargo test: build"
cargo test --no-run --message-format=json-render-diagnostics > target/test-build.json
node -e '
  for (const l of require("fs").readFileSync(process.argv[1], "utf8").split("\n")) {
    if (!l.startsWith("{")) continue;
    const m = JSON.parse(l);
    if (m.reason === "compiler-artifact" && m.profile.test && m.executable) console.log(m.executable);
  }' target/test-build.json > target/test-bins.txt
phase "native tests ($(wc -l < target/test-bins.txt) binaries) and the cluster test, in the background"
(
  status=0
  while read -r bin; do
    echo "     Running $bin"
    "$bin" || status=1
  done < target/test-bins.txt
  exit $status
) > target/native-tests.log 2>&1 &
native_tests=$!
background+=("$native_tests")
# The cluster job script on a real scheduler: a one-node Slurm cluster from Debian's packages,
# the tiny experiment as a two-task job array, the merged shards against the unsharded run.
COSMO_BIN="$PWD/target/debug/cosmo" bash scripts/cluster/slurm-test.sh > target/slurm-test.log 2>&1 &
slurm_test=$!
background+=("$slurm_test")
phase "wasm tests, doc tests"
cargo test --target wasm32-unknown-unknown --test wasm
cargo test --doc

# The node API (node/) over the nodejs build, against the native CLI; its example runs; its npm
# package, packed, installs into an empty folder and works there (tests/package). They run in
# node while the browser's build below compiles in cargo (one core each, a minute less).
phase "waiting for the npm packages"
wait "$npm_install" || { cat target/npm.log; echo "installing the npm packages or Chromium failed" >&2; exit 1; }
phase "node build, then node tests beside the browser build"
bash scripts/build-wasm.sh dev node
( npm run test:node && node node/example.js && bash scripts/pack-node.sh built && npm run test:package ) \
  > target/node-tests.log 2>&1 &
node_tests=$!
background+=("$node_tests")

# The browser app: type-checked, built into dist/ over the test-profile core, and driven in
# Chromium by Playwright (www/tests).
bash scripts/build-wasm.sh dev
wait "$node_tests" || { cat target/node-tests.log; echo "the node API tests failed" >&2; exit 1; }
cat target/node-tests.log
phase "waiting for the native tests and the cluster test"
wait "$native_tests" || { cat target/native-tests.log; echo "the native tests failed" >&2; exit 1; }
cat target/native-tests.log
wait "$slurm_test" || { cat target/slurm-test.log; echo "the cluster test failed" >&2; exit 1; }
cat target/slurm-test.log
phase "typecheck, vite build"
npm run typecheck
npm run build
phase "browser tests"
npm run test:e2e
phase "done"
