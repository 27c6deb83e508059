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
    return planner;
  } catch (e) {
    planner.free();
    throw e;
  } finally {
    signal?.removeEventListener("abort", abort);
  }
}
