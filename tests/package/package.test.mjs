// The npm package as a course would use it: the tarball `scripts/pack-node.sh` writes is
// installed into an empty folder with no network, its README's example runs with plain node,
// a TypeScript file type-checks against its types (and a misuse does not), and its ES module
// entry for pages loads the same core. Run after `bash scripts/pack-node.sh dev` (the test
// command does), with the native CLI at target/debug/cosmo or $COSMO_BIN.
import test from "node:test";
import assert from "node:assert/strict";
import { execFileSync, spawnSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, "../..");
const manifest = JSON.parse(fs.readFileSync(path.join(root, "node/package.json"), "utf8"));
const tarball = path.join(root, "target/package", `${manifest.name}-${manifest.version}.tgz`);
const CLI = process.env.COSMO_BIN ?? path.join(root, "target/debug/cosmo");

// One empty folder for the whole file: the install is the first test, the others use it.
const dir = fs.mkdtempSync(path.join(os.tmpdir(), "cosmo-package-"));
test.after(() => fs.rmSync(dir, { recursive: true, force: true }));

/** Run `node ARGS` in the install folder; its stdout, or the failure with its stderr. */
function node(...args) {
  const r = spawnSync(process.execPath, args, { cwd: dir, encoding: "utf8", timeout: 300_000 });
  assert.equal(r.status, 0, `node ${args.join(" ")} failed (${r.status ?? r.signal}):\n${r.stderr}`);
  return r.stdout;
}

/** Write a script of `lines` into the install folder as `name` and run it there; its stdout. */
function script(name, lines) {
  fs.writeFileSync(path.join(dir, name), lines.join("\n"));
  return node(name);
}

test("the tarball holds the package and nothing of the app or the Rust sources", () => {
  assert.ok(fs.existsSync(tarball), `${tarball} is missing: run bash scripts/pack-node.sh dev first`);
  // One version for the crate and the package.
  const cargo = fs.readFileSync(path.join(root, "Cargo.toml"), "utf8").match(/^version = "(.+)"$/m)[1];
  assert.equal(manifest.version, cargo, "node/package.json and Cargo.toml give other versions");
  assert.equal(manifest.license, "MIT");
  assert.ok(!manifest.private, "a private package cannot be published");
  const files = execFileSync("tar", ["tzf", tarball], { encoding: "utf8" }).trim().split("\n").sort();
  assert.deepEqual(files, [
    "package/LICENSE",
    "package/README.md",
    "package/example.js",
    "package/index.d.ts",
    "package/index.js",
    "package/package.json",
    "package/pkg/cosmo.d.ts",
    "package/pkg/cosmo.js",
    "package/pkg/cosmo_bg.wasm",
    "package/web/cosmo.d.ts",
    "package/web/cosmo.js",
    "package/web/cosmo_bg.wasm",
    "package/web/package.json",
  ]);
});

test("it installs into an empty folder with no network", () => {
  // --offline: npm may use no registry at all; the package has no dependencies to fetch.
  execFileSync("npm", ["install", "--offline", "--no-audit", "--no-fund", tarball], { cwd: dir, stdio: "pipe" });
  const installed = JSON.parse(fs.readFileSync(path.join(dir, "node_modules/cosmo-lab/package.json"), "utf8"));
  assert.equal(installed.version, manifest.version);
  assert.equal(JSON.parse(fs.readFileSync(path.join(dir, "package.json"), "utf8")).dependencies["cosmo-lab"].startsWith("file:"), true);
});

test("the README's example runs with plain node and says what it computed", () => {
  const readme = fs.readFileSync(path.join(dir, "node_modules/cosmo-lab/README.md"), "utf8");
  const example = readme.match(/```js\n([\s\S]*?)```/)[1];
  // The README shows the package's example.js, as it is.
  assert.equal(example, fs.readFileSync(path.join(dir, "node_modules/cosmo-lab/example.js"), "utf8"));
  fs.writeFileSync(path.join(dir, "example.js"), example);
  const out = node("example.js");
  const walked = out.match(/^cross: (-?\d+\.\d\d) units forward in 15 s healthy, (-?\d+\.\d\d) with module 2 fix-joint$/m);
  assert.ok(walked, out);
  // The shipped forward gait, as the CLI plays it.
  const native = JSON.parse(
    execFileSync(CLI, ["simulate", "cross", "--gait", path.join(root, "robots/gaits/cross.json"), "--json"], { encoding: "utf8" }),
  );
  assert.equal(walked[1], native.progress.toFixed(2));
  assert.notEqual(walked[1], walked[2], "a stuck module changed nothing");
  assert.match(out, /^failure space, up to 3 broken: 835 states$/m);
  assert.match(out, /^ {2}forward iteration 3\/3: best -?\d/m);
  assert.match(out, /^learned forward: -?\d+\.\d{3} units in 2 s$/m);
  const planned = out.match(/^plan: (\d+) vertices, coverage \d+(\.\d+)? %; the path to \(0, 2\): ((forward|backward|left|right)(, )?)+, ending at \((-?\d+\.\d\d), (-?\d+\.\d\d)\)$/m);
  assert.ok(planned, out);
  // The CLI's plan for the same options ends its path on the same vertex.
  const plan = JSON.parse(
    execFileSync(CLI, ["plan", "cross", "--iterations", "3", "--max-expansions", "2", "--seconds", "2", "--seed", "1", "--goal", "0,2", "--json"], { encoding: "utf8" }),
  );
  assert.equal(Number(planned[1]), plan.vertices.length);
  assert.deepEqual([planned[6], planned[7]], plan.path.end.map((v) => v.toFixed(2)));
});

test("a TypeScript file type-checks against the package's types, and a misuse does not", () => {
  fs.copyFileSync(path.join(here, "check.ts"), path.join(dir, "check.ts"));
  fs.writeFileSync(
    path.join(dir, "tsconfig.json"),
    JSON.stringify({
      compilerOptions: { strict: true, noEmit: true, module: "nodenext", moduleResolution: "nodenext", target: "es2022", types: [], lib: ["es2022", "esnext.disposable", "dom"] },
      files: ["check.ts"],
    }),
  );
  const tsc = path.join(root, "node_modules/typescript/bin/tsc");
  const r = spawnSync(process.execPath, [tsc, "-p", dir], { cwd: dir, encoding: "utf8" });
  assert.equal(r.status, 0, `tsc:\n${r.stdout}${r.stderr}`);
  // The same file with an option misspelt: the types must refuse it (they are not `any`).
  fs.writeFileSync(path.join(dir, "check.ts"), fs.readFileSync(path.join(here, "check.ts"), "utf8") + '\ncosmo.simulate(cross, { secnods: 2 });\n');
  const bad = spawnSync(process.execPath, [tsc, "-p", dir], { cwd: dir, encoding: "utf8" });
  assert.notEqual(bad.status, 0, "a misspelt option type-checked");
  assert.match(bad.stdout, /secnods/);
});

test("the ES module entry for pages loads the same core, and the main entry imports from ESM", () => {
  const got = JSON.parse(
    script("web.mjs", [
      'import fs from "node:fs";',
      'import { fileURLToPath } from "node:url";',
      'import { initSync, shippedRobotText, simulateJson } from "cosmo-lab/web";',
      'import cosmo from "cosmo-lab";',
      'initSync({ module: fs.readFileSync(fileURLToPath(import.meta.resolve("cosmo-lab/web/cosmo_bg.wasm"))) });',
      'const web = JSON.parse(simulateJson(shippedRobotText("cross"), "cross.robot", { seconds: 1, failures: "3:free" }));',
      'const cjs = cosmo.simulate(cosmo.loadRobot("cross"), { seconds: 1, failures: "3:free" });',
      "console.log(JSON.stringify({ web: web.trajectory_hash, cjs: cjs.trajectory_hash, progress: web.progress }));",
    ]),
  );
  const native = JSON.parse(execFileSync(CLI, ["simulate", "cross", "--seconds", "1", "--fail", "3:free", "--json"], { encoding: "utf8" }));
  assert.equal(got.web, native.trajectory_hash);
  assert.equal(got.cjs, native.trajectory_hash);
  assert.equal(got.progress, native.progress);
});

test("errors reach the caller as the README says", () => {
  const [unknown, two, range, module] = JSON.parse(
    script("errors.js", [
      'const cosmo = require("cosmo-lab");',
      "const said = [];",
      "for (const f of [",
      '  () => cosmo.loadRobot("no-such-robot"),',
      '  () => cosmo.parseRobot("name x\\nmodule a 0 0 pitch-y\\nmodule b 0 0 pitch-y\\n", "two.robot"),',
      '  () => cosmo.learn(cosmo.loadRobot("snake"), { iterations: 200000 }),',
      '  () => cosmo.simulate(cosmo.loadRobot("cross"), { failures: "12:fix" }),',
      "]) {",
      "  try { f(); said.push(null); } catch (e) { said.push(e instanceof Error ? e.message : String(e)); }",
      "}",
      "console.log(JSON.stringify(said));",
    ]),
  );
  assert.match(unknown, /^no-such-robot: neither a shipped robot \(cross, .*\) nor a readable file \(ENOENT\)$/);
  assert.match(two, /^two\.robot:3: /);
  assert.match(range, /iterations = 200000 is out of range: expected 1 to 100 000/);
  assert.match(module, /12/);
});
