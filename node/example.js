// CoSMO Lab from node: the cross walks with its shipped gaits, healthy and with a stuck module,
// learns a little and plans a little. Run: node example.js (this file is the example of the
// package's README; in the repo, after `npm run build:node`).
"use strict";
const cosmo = require("cosmo-lab");

const cross = cosmo.loadRobot("cross");
const gaits = cosmo.shippedGaits("cross");
const healthy = cosmo.simulate(cross, { gait: gaits, primitive: "forward", seconds: 15 });
const broken = cosmo.simulate(cross, { gait: gaits, primitive: "forward", seconds: 15, failures: "2:fix" });
console.log(`${cross.name}: ${healthy.progress.toFixed(2)} units forward in 15 s healthy, ${broken.progress.toFixed(2)} with module 2 fix-joint`);
console.log(`failure space, up to 3 broken: ${cosmo.failureSpaceSize(cross.modules, 3)} states`);

// A tiny learning run (the method's budget is 20 particles x 200 iterations of 15 s trials).
const learned = JSON.parse(
  cosmo.learn(cross, { primitives: ["forward"], particles: 4, iterations: 3, seconds: 2, seed: 1 }, (p) =>
    console.log(`  ${p.primitive} iteration ${p.iteration}/${p.iterations}: best ${p.best.toFixed(3)}`)),
);
console.log(`learned forward: ${learned.primitives.forward.fitness.toFixed(3)} units in 2 s`);

// A tiny plan (the method's budget is 300 iterations x 10 expansions of 15 s primitives).
const plan = cosmo.plan(cross, gaits, { iterations: 3, expansions: 2, seconds: 2, seed: 1, goal: [0, 2] });
const [x, y] = plan.path.end;
console.log(`plan: ${plan.vertices.length} vertices, coverage ${plan.coverage_percent} %; the path to (0, 2): ${plan.path.primitives.join(", ")}, ending at (${x.toFixed(2)}, ${y.toFixed(2)})`);
