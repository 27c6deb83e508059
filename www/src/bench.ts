// Browser benchmarks (bench.html): the figures issue 6 sets targets for, printed as measured.
// scripts/bench-browser.mjs opens this page in Chromium and prints the same lines.
import { WorkerPool } from "./pool";
import { learnInPool } from "./learn";

const out = document.getElementById("out")!;
const lines: string[] = [];
function print(s: string) {
  lines.push(s);
  out.textContent = lines.join("\n");
  console.log(s);
}
const spawn = () => new Worker(new URL("./eval-worker.ts", import.meta.url), { type: "module" });
const median = (v: number[]) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)];
const q = new URLSearchParams(location.search);
const repeats = Number(q.get("repeats") ?? 9);

async function main() {
  const core = await import("../pkg/cosmo.js");
  await core.default();
  const robot = core.shippedRobotText("cross")!;
  // The problem exactly as a learning run builds it, and the gait `cosmo bench` times: the
  // default travelling wave (its parameters from a zero-second simulation's report).
  const learner = new core.Learner(robot, "robots/cross.robot", {
    primitives: ["forward"],
    particles: 2,
    iterations: 1,
    seconds: 15,
    warmStart: core.shippedGaitText("cross")!,
  });
  const { problem } = learner.ask() as { problem: string };
  learner.free();
  const wave = core.simulate(robot, "robots/cross.robot", { seconds: 0 }) as { gait: number[] };
  const candidate = new Float64Array(wave.gait);

  // 1. One evaluation at a time in one worker.
  const one = new WorkerPool(1, spawn);
  await one.run([{ problem, candidate }]); // warm up: load, compile, first run
  const times: number[] = [];
  for (let i = 0; i < repeats; i++) {
    const t = performance.now();
    const [s] = await one.run([{ problem, candidate }]);
    times.push(performance.now() - t);
    if (i === 0) print(`progress of the default wave: ${s[0]} units`);
  }
  print(`evaluation (cross, 15 s): median ${median(times).toFixed(1)} ms, min ${Math.min(...times).toFixed(1)}, max ${Math.max(...times).toFixed(1)} over ${repeats}`);

  // 2. A learning run on 1 and on 2 workers: the same evaluations, the same result.
  const options = { primitives: ["forward"], optimizer: "pso" as const, particles: 8, iterations: Number(q.get("iterations") ?? 4), seed: 3, seconds: 15, failures: "" };
  const rates: number[] = [];
  const results: string[] = [];
  for (const size of [1, 2]) {
    const pool = size === 1 ? one : new WorkerPool(size, spawn);
    if (size > 1) await pool.run(Array.from({ length: size }, () => ({ problem, candidate })));
    let evals = 0;
    const t = performance.now();
    results.push(await learnInPool(robot, "robots/cross.robot", options, pool, (p) => (evals = p.evaluations)));
    const s = (performance.now() - t) / 1000;
    rates.push(evals / s);
    print(`learning on ${size} worker${size > 1 ? "s" : ""}: ${evals} evaluations in ${s.toFixed(2)} s, ${(evals / s).toFixed(1)} evaluations/s`);
    pool.terminate();
  }
  print(`speed-up 2 workers / 1: ${(rates[1] / rates[0]).toFixed(2)}x; same gait file: ${results[0] === results[1]}`);
  print("done");
}

main().catch((e) => print(`error: ${e instanceof Error ? e.message : String(e)}`));
