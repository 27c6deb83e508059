// The node API against the native CLI: same simulation bits, same learned gait file; errors.
"use strict";
const test = require("node:test");
const assert = require("node:assert/strict");
const { execFileSync } = require("node:child_process");
const path = require("node:path");
const cosmo = require("../index.js");

const CLI = process.env.COSMO_BIN ?? path.join(__dirname, "../../target/debug/cosmo");
const cli = (...args) => execFileSync(CLI, args, { encoding: "utf8" });

test("a simulation is the native one, bit for bit", () => {
  const cross = cosmo.loadRobot("cross");
  assert.equal(cross.modules, 9);
  const report = cosmo.simulate(cross, { gait: cosmo.shippedGaits("cross"), primitive: "left", seconds: 2, failures: "3:free" });
  const gaitFile = path.join(__dirname, "../../robots/gaits/cross.json");
  const native = JSON.parse(cli("simulate", "cross", "--gait", gaitFile, "--primitive", "left", "--seconds", "2", "--fail", "3:free", "--json"));
  assert.equal(report.trajectory_hash, native.trajectory_hash);
  assert.deepEqual(report.position, native.position);
  assert.ok(report.progress > 0);
});

test("a learning run is the native one, byte for byte", () => {
  const snake = cosmo.loadRobot("snake");
  const seen = [];
  const text = cosmo.learn(snake, { primitives: ["backward"], particles: 3, iterations: 2, seconds: 1, seed: 8 }, (p) => seen.push(p.iteration));
  assert.deepEqual(seen, [1, 2]);
  assert.equal(text, cli("learn", "snake", "--primitive", "backward", "--particles", "3", "--iterations", "2", "--seconds", "1", "--seed", "8"));
});

test("a plan is the native one, tree bit for bit, and a recovery its report", () => {
  const cross = cosmo.loadRobot("cross");
  const gaits = cosmo.shippedGaits("cross");
  let iterations = 0;
  const report = cosmo.plan(cross, gaits, { iterations: 3, expansions: 2, seconds: 2, seed: 6, goal: [2, 1] }, () => iterations++);
  assert.equal(iterations, 3);
  const native = JSON.parse(cli("plan", "cross", "--iterations", "3", "--max-expansions", "2", "--seconds", "2", "--seed", "6", "--goal", "2,1", "--json"));
  for (const k of ["vertices", "edges", "coverage_percent", "path", "stats"]) assert.deepEqual(report[k], native[k], k);
  // It is the CLI's plan file: the same inputs, so `cosmo replay` replays it.
  assert.deepEqual(report.inputs, native.inputs);
  const rec = cosmo.recover(cosmo.loadRobot("snake"), cosmo.shippedGaits("snake"), { failures: "2:fix", threshold: 99, planIterations: 2, seconds: 1, learnIterations: 1, particles: 2, rounds: 1 });
  const nativeRec = JSON.parse(cli("recover", "snake", "--fail", "2:fix", "--threshold", "99", "--iterations", "2", "--seconds", "1", "--learn-iterations", "1", "--particles", "2", "--rounds", "1", "--json"));
  assert.deepEqual(rec.steps, nativeRec.steps);
  assert.equal(rec.outcome, "not_recovered");
  // It is the CLI's recovery file: the same inputs, so `cosmo recover --rerun` runs it again.
  assert.deepEqual(rec.inputs, nativeRec.inputs);
});

test("a route is the native one, walk and alarms bit for bit", () => {
  const cross = cosmo.loadRobot("cross");
  const options = { goal: [2, 0], radius: 1, seconds: 3, iterations: 2, expansions: 2, seed: 3, world: "friction=0.9,noise=0.02", failures: "4:free", failAt: 0.5, maxPrimitives: 4 };
  const report = cosmo.route(cross, cosmo.shippedGaits("cross"), options);
  const native = JSON.parse(cli("route", "cross", "--goal", "2,0", "--radius", "1", "--seconds", "3", "--iterations", "2", "--max-expansions", "2", "--seed", "3", "--world", "friction=0.9,noise=0.02", "--fail", "4:free", "--fail-at", "0.5", "--max-primitives", "4", "--json"));
  assert.deepEqual(report, native);
  assert.equal(report.detections[0].detection.module, 4);
  assert.equal(report.detections[0].detection.kind, "free");
  assert.throws(() => cosmo.route(cross, cosmo.shippedGaits("cross"), { goal: [2, 0], wrold: "" }), /route options: unknown field `wrold`/);
  assert.throws(() => cosmo.route(cross, cosmo.shippedGaits("cross"), { world: "friction=9" }), /world friction = 9 is out of range: expected 0.3 to 2/);
});

test("a gait file learned at other physics plans and recovers at that physics, as the CLI does", () => {
  const fs = require("node:fs");
  const os = require("node:os");
  const cross = cosmo.loadRobot("cross");
  const options = { iterations: 2, expansions: 2, seconds: 1, seed: 4 };
  const shipped = cosmo.plan(cross, cosmo.shippedGaits("cross"), options);
  // The shipped cross gaits, recorded as learned at 1/100 s with 6 iterations and 2 PGS passes.
  const file = JSON.parse(cosmo.shippedGaits("cross"));
  file.learning.physics = { ...shipped.physics, dt_s: 0.01, solver_iterations: 6, pgs_iterations: 2 };
  file.learning.dt_s = 0.01;
  file.learning.solver_iterations = 6;
  const text = JSON.stringify(file);
  const gaitFile = path.join(fs.mkdtempSync(path.join(os.tmpdir(), "cosmo-node-")), "cross.json");
  fs.writeFileSync(gaitFile, text);
  const report = cosmo.plan(cross, text, options);
  const native = JSON.parse(cli("plan", "cross", "--gait", gaitFile, "--iterations", "2", "--max-expansions", "2", "--seconds", "1", "--seed", "4", "--json"));
  assert.deepEqual(report.physics, file.learning.physics);
  assert.deepEqual(report.vertices, native.vertices);
  // The same plan at the shipped gaits' physics is another tree: the file's physics planned it.
  assert.notDeepEqual(shipped.vertices, report.vertices);
  const rec = cosmo.recover(cross, text, { failures: "0:fix", threshold: 99, planIterations: 2, seconds: 1, learnIterations: 1, particles: 2, rounds: 1 });
  const nativeRec = JSON.parse(cli("recover", "cross", "--gait", gaitFile, "--fail", "0:fix", "--threshold", "99", "--iterations", "2", "--seconds", "1", "--learn-iterations", "1", "--particles", "2", "--rounds", "1", "--json"));
  assert.deepEqual(rec.steps, nativeRec.steps);
  // At that physics, recorded: the recovery file says so, as the CLI's does.
  assert.deepEqual(rec.inputs.physics, file.learning.physics);
  assert.deepEqual(rec.inputs.physics, nativeRec.inputs.physics);
  // node's files are the CLI's: `cosmo replay` replays the plan bit for bit, and `cosmo
  // recover --rerun` runs the recovery again to the same report.
  const dir = path.dirname(gaitFile);
  const withGoal = cosmo.plan(cross, text, { ...options, goal: [1, 1] });
  fs.writeFileSync(path.join(dir, "plan.json"), JSON.stringify(withGoal));
  const replayed = JSON.parse(cli("replay", path.join(dir, "plan.json"), "--json"));
  assert.equal(replayed.same_state, true);
  assert.equal(replayed.vertex, withGoal.path.vertex);
  fs.writeFileSync(path.join(dir, "recovery.json"), JSON.stringify(rec));
  const rerun = JSON.parse(cli("recover", "--rerun", path.join(dir, "recovery.json"), "--json"));
  assert.deepEqual(rerun.steps, rec.steps);
  assert.equal(rerun.outcome, rec.outcome);
});

test("bad input is a clear error", () => {
  assert.throws(() => cosmo.parseRobot("name x\nmodule a 0 0 pitch-y\nmodule b 0 0 pitch-y\n", "two.robot"), /two\.robot:3:/);
  assert.throws(() => cosmo.loadRobot("no-such-robot"), /neither a shipped robot/);
  assert.throws(() => cosmo.learn(cosmo.loadRobot("snake"), { primitives: ["left"] }), /line-shaped/);
  assert.throws(() => cosmo.learn(cosmo.loadRobot("snake"), { particels: 3 }), /unknown field `particels`/);
  // The core's limits, as the CLI states them (tests/hostile.rs runs the same values there).
  const snake = cosmo.loadRobot("snake");
  assert.throws(() => cosmo.learn(snake, { iterations: 200000 }), /iterations = 200000 is out of range: expected 1 to 100 000/);
  assert.throws(() => cosmo.learn(snake, { seconds: 0 }), /seconds = 0 is out of range: expected more than 0 and at most 600 s/);
  assert.throws(() => cosmo.plan(snake, cosmo.shippedGaits("snake"), { iterations: 0 }), /iterations = 0 is out of range: expected 1 to 100 000/);
  assert.equal(cosmo.failureSpaceSize(16, 3, ["fix"]), 697n);
  assert.equal(cosmo.failureSpaceSize(16, 3, ["free"]), 697n);
  // Wrapped or repeated arguments are refused, not read as something else.
  assert.throws(() => cosmo.failureSpaceSize(16, -1), /maxBroken must be a whole number/);
  assert.throws(() => cosmo.failureSpaceSize(16, 3, ["free", "free"]), /kinds must be distinct/);
});
