// Planning in the browser (A4, method §6.3): the RRT (the core's `Planner`, the same search as
// `cosmo plan`) runs here and holds the tree, its snapshots as bytes; the primitives of every
// expansion go to the worker pool, each worker simulating one from the vertex's bytes. Only
// bookkeeping happens on this thread.
import type { WorkerPool } from "./pool";

export interface PlanOptions {
  iterations: number;
  expansions: number;
  seed: number;
  seconds: number;
  failures: string;
  /** The physics to plan with (default: what the gait file records it was learned with). */
  physics?: Record<string, unknown>;
}

// The full build (www/pkg-full, feature `planning`): snapshots as bytes, the planner, recovery
// and experiments. Loaded on first use; the page opens with the lighter www/pkg.
type Core = typeof import("../pkg-full/cosmo.js");
export type Planner = InstanceType<Core["Planner"]>;

let core: Promise<Core> | null = null;
/** The full core on this thread, loaded on first use. */
export function loadFullCore(): Promise<Core> {
  core ??= import("../pkg-full/cosmo.js").then(async (m) => {
    await m.default();
    return m;
  });
  return core;
}

export interface PlanProgress {
  /** Iterations finished, and the budget. */
  done: number;
  total: number;
  vertices: number;
  coverage: number;
  /** Primitive simulations so far. */
  propagations: number;
}

/** Coverages of finished plans in this tab, by their exact inputs (sessionStorage: a lesson's
 * steps are pages of one tab). The same inputs give the same plan bit for bit, so a recovery
 * asking for a plan run before (a lesson's healthy cross) takes its coverage instead of
 * planning again. */
const PLANS_KEY = "cosmo-lab-plans";
const PLANS_KEPT = 40;

/** A plan's exact inputs as a key: its problem as the core resolved it (robot, failures, gaits,
 * physics, primitives), its budget and its seed, hashed (two 32-bit FNV-1a lanes and the
 * length: `crypto.subtle` is missing on a page served over plain http). */
export function planKey(planner: Planner, o: PlanOptions): string {
  const text = `${planner.problem()}\n${o.iterations} ${o.expansions} ${o.seed} ${o.seconds} ${o.failures}`;
  let a = 0x811c9dc5;
  let b = 0x01000193 ^ 0x5bd1e995;
  for (let i = 0; i < text.length; i++) {
    const c = text.charCodeAt(i);
    a = Math.imul(a ^ c, 0x01000193) >>> 0;
    b = Math.imul(b ^ c, 0x01000193 + 2 * i + 1) >>> 0;
  }
  return `${a.toString(16).padStart(8, "0")}${b.toString(16).padStart(8, "0")}-${text.length}`;
}

function keptPlans(): [string, number][] {
  try {
    const v = JSON.parse(sessionStorage.getItem(PLANS_KEY) ?? "[]") as unknown;
    return Array.isArray(v) ? (v.filter((e) => Array.isArray(e) && typeof e[0] === "string" && typeof e[1] === "number") as [string, number][]) : [];
  } catch {
    return [];
  }
}

/** Keep a finished plan's coverage under its key. */
export function rememberCoverage(key: string, coverage: number) {
  try {
    const kept = keptPlans().filter(([k]) => k !== key);
    kept.push([key, coverage]);
    sessionStorage.setItem(PLANS_KEY, JSON.stringify(kept.slice(-PLANS_KEPT)));
  } catch {
    // no storage (a sandboxed embed): nothing kept
  }
}

/** The coverage of a plan of these inputs finished before in this tab, if any. */
export async function knownCoverage(robotText: string, file: string, gaitText: string, o: PlanOptions): Promise<number | null> {
  const { Planner } = await loadFullCore();
  const planner = new Planner(robotText, file, gaitText, o);
  try {
    const key = planKey(planner, o);
    return keptPlans().find(([k]) => k === key)?.[1] ?? null;
  } finally {
    planner.free();
  }
}

/**
 * Plan for a robot file's robot with a gait file's gaits. `onIteration` is told after every
 * finished iteration (draw the tree from `planner.vertices(n)`). Resolves with the planner
 * (the caller frees it) when the budget is spent, or when `signal` aborts (the tree so far).
 */
export async function planInPool(
  robotText: string,
  file: string,
  gaitText: string,
  options: PlanOptions,
  pool: WorkerPool,
  onIteration: (planner: Planner, p: PlanProgress) => void,
  signal?: AbortSignal,
): Promise<Planner> {
  const { Planner } = await loadFullCore();
  const planner = new Planner(robotText, file, gaitText, options);
  try {
    await growInPool(planner, pool, onIteration, signal);
    const [done, total] = planner.iterations();
    if (done === total) rememberCoverage(planKey(planner, options), planner.coverage());
    return planner;
  } catch (e) {
    planner.free();
    throw e;
  }
}

/**
 * Grow `planner`'s tree to its end (budget spent, goal region reached for a route's plan, or
 * `signal` aborted), every expansion's primitives in the pool; `onIteration` is told after every
 * finished iteration.
 */
export async function growInPool(planner: Planner, pool: WorkerPool, onIteration: (planner: Planner, p: PlanProgress) => void, signal?: AbortSignal): Promise<void> {
  const problem = planner.problem();
  let propagations = 0;
  const abort = () => planner.cancel();
  signal?.addEventListener("abort", abort);
  // Cancelled while the core was loading: the abort event has gone by.
  if (signal?.aborted) abort();
  try {
    for (;;) {
      const next = planner.ask() as
        | null
        | { type: "iterated" }
        | { type: "propagate"; vertex: number; primitives: number[]; snapshot: Uint8Array };
      if (next === null) break;
      if (next.type === "iterated") {
        const [done, total] = planner.iterations();
        onIteration(planner, { done, total, vertices: planner.vertexCount(), coverage: planner.coverage(), propagations });
        continue;
      }
      const states = await pool.propagate(problem, next.snapshot, next.primitives);
      propagations += states.length;
      planner.tell(states);
    }
  } finally {
    signal?.removeEventListener("abort", abort);
  }
}
