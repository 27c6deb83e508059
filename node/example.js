// CoSMO Lab from node: the cross with its shipped gait, the same robot with a broken module,
// and a tiny learning run. Run: node node/example.js (after `bash scripts/build-wasm.sh release node`).
"use strict";
const cosmo = require("./index.js");

const cross = cosmo.loadRobot("cross");
const gait = cosmo.shippedGaits("cross");
const healthy = cosmo.simulate(cross, { gait, primitive: "forward", seconds: 15 });
const broken = cosmo.simulate(cross, { gait, primitive: "forward", seconds: 15, failures: "2:fix" });
console.log(`${cross.name}: ${healthy.progress.toFixed(2)} units forward in 15 s healthy, ${broken.progress.toFixed(2)} with module 2 fix-joint`);
console.log(`failure space, up to 3 broken: ${cosmo.failureSpaceSize(cross.modules, 3)} states`);
const learned = JSON.parse(
  cosmo.learn(cross, { primitives: ["forward"], particles: 4, iterations: 3, seconds: 2, seed: 1 }, (p) =>
    console.log(`  ${p.primitive} iteration ${p.iteration}/${p.iterations}: best ${p.best.toFixed(3)}`)),
);
console.log(`learned forward: ${learned.primitives.forward.fitness.toFixed(3)} units in 2 s`);
