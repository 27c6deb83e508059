// Browser benchmarks (bench.html): the figures issue 6 sets targets for, printed as measured.
// scripts/bench-browser.mjs opens this page in Chromium and prints the same lines.
import { WorkerPool } from "./pool";
import { learnInPool } from "./learn";
import { planInPool } from "./plan";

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
  // The thesis's swarm of 20 by default: a batch of 20 on 2 workers is 10 each.
  const options = { primitives: ["forward"], optimizer: "pso" as const, particles: Number(q.get("particles") ?? 20), iterations: Number(q.get("iterations") ?? 4), seed: 3, seconds: 15, failures: "" };
  // Alternating 1 and 2 workers, three times each: this machine's speed drifts between runs, so
  // each pair runs back to back and the best of each size is compared too.
  const pools = new Map<number, WorkerPool>([[1, one]]);
  const two = new WorkerPool(2, spawn);
  await two.run([{ problem, candidate }, { problem, candidate }]);
  pools.set(2, two);
  const best = new Map<number, number>();
  const results: string[] = [];
  for (let round = 0; round < 3; round++) {
    const rates: number[] = [];
    for (const size of [1, 2]) {
      let evals = 0;
      const t = performance.now();
      results.push(await learnInPool(robot, "robots/cross.robot", options, pools.get(size)!, (p) => (evals = p.evaluations)));
      const s = (performance.now() - t) / 1000;
      rates.push(evals / s);
      best.set(size, Math.max(best.get(size) ?? 0, evals / s));
      print(`learning on ${size} worker${size > 1 ? "s" : ""}: ${evals} evaluations in ${s.toFixed(2)} s, ${(evals / s).toFixed(1)} evaluations/s`);
    }
    print(`speed-up 2 workers / 1, round ${round + 1}: ${(rates[1] / rates[0]).toFixed(2)}x`);
  }
  print(`speed-up 2 workers / 1, best of 3 each: ${(best.get(2)! / best.get(1)!).toFixed(2)}x; same gait file every time: ${results.every((r) => r === results[0])}`);
  one.terminate();
  two.terminate();
  print("done");
}

/** `?plan=N`: one cross plan of N iterations (seed `seed`, shipped gaits) on a pool of `workers`
 * (default: one per core); its report is left in `window.planReport` for comparing with the CLI. */
async function plan() {
  const core = await import("../pkg/cosmo.js");
  await core.default();
  const robot = core.shippedRobotText("cross")!;
  const gaits = core.shippedGaitText("cross")!;
  const pool = new WorkerPool(Number(q.get("workers") ?? WorkerPool.defaultSize()), spawn);
  const options = { iterations: Number(q.get("plan")), expansions: 10, seed: Number(q.get("seed") ?? 0), seconds: 15, failures: "" };
  const t = performance.now();
  let last = t;
  const planner = await planInPool(robot, "robots/cross.robot", gaits, options, pool, (_, p) => {
    if (performance.now() - last > 10_000) {
      last = performance.now();
      print(`plan: iteration ${p.done}/${p.total}, ${p.vertices} vertices, ${((last - t) / 1000).toFixed(1)} s`);
    }
  });
  const s = (performance.now() - t) / 1000;
  print(`plan (cross, ${options.iterations} iterations, ${pool.size} workers): ${s.toFixed(2)} s, ${planner.vertexCount()} vertices, coverage ${planner.coverage().toFixed(2)} %`);
  (window as unknown as { planReport: string }).planReport = planner.report();
  planner.free();
  pool.terminate();
  print("done");
}

(q.has("plan") ? plan() : main()).catch((e) => print(`error: ${e instanceof Error ? e.message : String(e)}`));
