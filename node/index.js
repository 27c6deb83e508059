// CoSMO Lab from node: a small typed API (index.d.ts) over the core's nodejs WebAssembly build
// (node/pkg, `bash scripts/build-wasm.sh release node`). Same core, same numbers as the CLI and
// the browser.
"use strict";
const fs = require("node:fs");
const core = require("./pkg/cosmo.js");

/** A robot: its file text and the name it goes by in errors. */
class Robot {
  constructor(text, file) {
    const summary = core.checkRobot(text, file); // throws FILE:LINE: message
    this.text = text;
    this.file = file;
    this.name = summary.name;
    this.modules = summary.modules;
  }
}

/** The names of the shipped robots. */
function shippedRobots() {
  return core.shippedRobots();
}

/** A shipped robot by name, or a robot file by path. */
function loadRobot(nameOrPath) {
  const shipped = core.shippedRobotText(nameOrPath);
  if (shipped !== undefined) return new Robot(shipped, `robots/${nameOrPath}.robot`);
  let text;
  try {
    text = fs.readFileSync(nameOrPath, "utf8");
  } catch (e) {
    throw new Error(`${nameOrPath}: neither a shipped robot (${core.shippedRobots().join(", ")}) nor a readable file (${e.code ?? e.message})`);
  }
  return new Robot(text, nameOrPath);
}

/** Parse a robot file's text. */
function parseRobot(text, file = "robot.robot") {
  return new Robot(text, file);
}

/** The shipped gait file (JSON text) of a shipped robot, or undefined. */
function shippedGaits(name) {
  return core.shippedGaitText(name);
}

/** Simulate: the report of `cosmo simulate --json`. */
function simulate(robot, options = {}) {
  return JSON.parse(core.simulateJson(robot.text, robot.file, options));
}

/**
 * Learn gaits (PSO or CMA-ES over A3): the gait file text `cosmo learn` writes for the same
 * options. Evaluations run one after the other in this thread.
 */
function learn(robot, options = {}, onProgress = () => {}) {
  const learner = new core.Learner(robot.text, robot.file, options);
  try {
    for (;;) {
      const batch = learner.ask();
      if (batch === null) break;
      const evaluator = new core.Evaluator(batch.problem);
      const n = batch.candidates.length;
      const values = new Float64Array(n);
      const diverged = new Uint8Array(n);
      const inaccurate = new Uint8Array(n);
      try {
        batch.candidates.forEach((c, i) => {
          const s = evaluator.evaluate(c);
          values[i] = s[0];
          diverged[i] = s[1];
          inaccurate[i] = s[2];
        });
      } finally {
        evaluator.free();
      }
      const p = learner.tell(values, diverged, inaccurate);
      if (p) onProgress(p);
    }
    return learner.finish();
  } finally {
    learner.free();
  }
}

/**
 * Plan (the CoSMO RRT, A4): the plan file `cosmo plan --out` writes for the same options
 * (without its timings; `cosmo replay` replays it), with the path to `goal` ([x, y]) if given. Primitives run one after the other
 * in this thread, each from its vertex's snapshot bytes as a browser worker runs them.
 */
function plan(robot, gaitText, options = {}, onIteration = () => {}) {
  const { goal, ...rest } = options;
  const planner = new core.Planner(robot.text, robot.file, gaitText, rest);
  const worker = new core.PlanWorker(planner.problem());
  try {
    for (;;) {
      const next = planner.ask();
      if (next === null) break;
      if (next.type === "iterated") {
        const [done, total] = planner.iterations();
        onIteration({ done, total, vertices: planner.vertexCount(), coverage: planner.coverage() });
        continue;
      }
      planner.tell(next.primitives.map((p) => worker.propagate(next.snapshot, p)));
    }
    return JSON.parse(goal ? planner.report(goal[0], goal[1]) : planner.report());
  } finally {
    worker.free();
    planner.free();
  }
}

/**
 * Recover a broken robot (A5): the recovery file `cosmo recover --json` writes for the same options (the report with its inputs; `cosmo recover --rerun` runs it again).
 * Its plans and learning runs run one after the other in this thread.
 */
function recover(robot, gaitText, options) {
  const rec = new core.RecoveryRun(robot.text, robot.file, gaitText, options);
  try {
    for (;;) {
      const req = rec.ask();
      if (req === null) break;
      const r = { text: req.robot, file: req.file };
      if (req.type === "plan") rec.tellPlan(plan(r, req.gaits, req.options).coverage_percent);
      else rec.tellLearned(learn(r, req.options));
    }
    return JSON.parse(rec.finish());
  } finally {
    rec.free();
  }
}

/**
 * A route (method §11): plan to `options.goal`, walk there in `options.world`, with
 * `options.failures` breaking on the way at `options.failAt` and the detector naming them; the
 * report `cosmo route --json` writes for the same options, bit for bit. Runs in this thread.
 */
function route(robot, gaitText, options = {}) {
  return JSON.parse(core.route(robot.text, robot.file, gaitText, options));
}

/** Size of the failure space (E2.2), as a BigInt. */
function failureSpaceSize(modules, maxBroken, kinds = ["fix", "free"]) {
  // Whole numbers only: WebAssembly would wrap -1 to 4294967295 and read NaN as 0.
  for (const [name, v] of [["modules", modules], ["maxBroken", maxBroken]])
    if (!Number.isSafeInteger(v) || v < 0) throw new Error(`failureSpaceSize: ${name} must be a whole number ≥ 0, not ${v}`);
  const known = new Set(["fix", "free"]);
  if (!Array.isArray(kinds) || kinds.length === 0 || kinds.some((k) => !known.has(k)) || new Set(kinds).size !== kinds.length)
    throw new Error(`failureSpaceSize: kinds must be distinct "fix" and "free", not ${JSON.stringify(kinds)}`);
  return BigInt(core.failureSpaceSize(modules, maxBroken, kinds.length > 1));
}

module.exports = { Robot, shippedRobots, loadRobot, parseRobot, shippedGaits, simulate, learn, plan, route, recover, failureSpaceSize };
