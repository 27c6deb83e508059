// Runs the same simulations through the WebAssembly bindings (node) and the native CLI and
// checks that they agree bit for bit. Usage: node wasm-vs-native.mjs PKG/cosmo.js COSMO_BINARY
import { createRequire } from "node:module";
import { execFileSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { resolve } from "node:path";

const [pkg, cli] = process.argv.slice(2);
const cosmo = createRequire(import.meta.url)(resolve(pkg));
const cases = [
  ["cross", "forward", 2, "", 0],
  ["dog", "left", 2, "3:fix,6:free", 0.5],
  ["lizard", "backward", 1, "", 0],
];
let failed = 0;
for (const [robot, primitive, seconds, fail, failAt] of cases) {
  const text = readFileSync(`robots/${robot}.robot`, "utf8");
  const wasm = JSON.parse(
    cosmo.simulateJson(text, `robots/${robot}.robot`, {
      primitive,
      seconds,
      failures: fail,
      failAtS: failAt,
    }),
  );
  const args = ["simulate", robot, "--primitive", primitive, "--seconds", `${seconds}`, "--json"];
  if (fail) args.push("--fail", fail, "--fail-at", `${failAt}`);
  const native = JSON.parse(execFileSync(cli, args, { encoding: "utf8" }));
  const same =
    wasm.trajectory_hash === native.trajectory_hash &&
    wasm.position[0] === native.position[0] &&
    wasm.position[1] === native.position[1] &&
    wasm.steps === native.steps;
  console.log(
    `${same ? "ok  " : "FAIL"} ${robot} ${primitive}: wasm ${wasm.trajectory_hash} native ${native.trajectory_hash}`,
  );
  if (!same) failed++;
}
// Unknown options are refused by name.
try {
  cosmo.simulateJson(readFileSync("robots/cross.robot", "utf8"), "cross", { secs: 1 });
  console.log("FAIL unknown option accepted");
  failed++;
} catch (e) {
  const ok = String(e.message).includes("unknown field `secs`");
  console.log(`${ok ? "ok  " : "FAIL"} unknown option: ${e.message}`);
  if (!ok) failed++;
}
// A malformed robot is an error with its line, not a crash.
try {
  cosmo.checkRobot("name x\nmodule a 0 0 pitch-y\nmodule b 0 0 pitch-y", "bad.robot");
  console.log("FAIL malformed robot accepted");
  failed++;
} catch (e) {
  const ok = String(e.message).startsWith("bad.robot:3: two modules in cell");
  console.log(`${ok ? "ok  " : "FAIL"} malformed robot: ${e.message}`);
  if (!ok) failed++;
}
if (failed) {
  console.error(`${failed} wasm/native comparisons failed`);
  process.exit(1);
}
