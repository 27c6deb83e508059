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

test("bad input is a clear error", () => {
  assert.throws(() => cosmo.parseRobot("name x\nmodule a 0 0 pitch-y\nmodule b 0 0 pitch-y\n", "two.robot"), /two\.robot:3:/);
  assert.throws(() => cosmo.loadRobot("no-such-robot"), /neither a shipped robot/);
  assert.throws(() => cosmo.learn(cosmo.loadRobot("snake"), { primitives: ["left"] }), /line-shaped/);
  assert.throws(() => cosmo.learn(cosmo.loadRobot("snake"), { particels: 3 }), /unknown field `particels`/);
  assert.equal(cosmo.failureSpaceSize(16, 3, ["fix"]), 697n);
});
