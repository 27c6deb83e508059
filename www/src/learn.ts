// Learning in the browser: the ask/tell optimiser (the core's `Learner`, the same code as
// `cosmo learn`) runs here, in one place; every batch of fitness evaluations goes to the worker
// pool. Only bookkeeping happens on this thread: the simulations run in the pool.
import type { WorkerPool } from "./pool";

export interface LearnOptions {
  primitives: string[];
  optimizer: "pso" | "cmaes";
  particles: number;
  iterations: number;
  seed: number;
  seconds: number;
  failures: string;
  maxHingeSeparationMm?: number;
  warmStart?: string;
  /** The physics to learn with, as a gait file's `learning.physics` records it (default: the default physics). */
  physics?: Record<string, unknown>;
}

export interface LearnProgress {
  primitive: string;
  iteration: number;
  iterations: number;
  best: number;
  mean: number;
  evaluations: number;
  /** Iterations done and in all, every primitive. */
  done: number;
  total: number;
}

type Core = typeof import("../pkg/cosmo.js");
let core: Promise<Core> | null = null;
/** The core on this thread, loaded on first use (the page does not need it to open). */
function loadSlimCore(): Promise<Core> {
  core ??= import("../pkg/cosmo.js").then(async (m) => {
    await m.default();
    return m;
  });
  return core;
}

/**
 * Learn gaits for a robot file's robot; returns the gait file's text (as `cosmo learn` writes
 * it). `signal` cancels: the promise rejects with an AbortError and nothing is kept.
 */
export async function learnInPool(
  robotText: string,
  file: string,
  options: LearnOptions,
  pool: WorkerPool,
  onProgress: (p: LearnProgress) => void,
  signal?: AbortSignal,
): Promise<string> {
  const { Learner } = await loadSlimCore();
  const learner = new Learner(robotText, file, { ...options, warmStart: options.warmStart ?? "" });
  const abort = () => pool.cancel();
  signal?.addEventListener("abort", abort);
  try {
    for (;;) {
      if (signal?.aborted) throw new DOMException("learning cancelled", "AbortError");
      const batch = learner.ask() as { problem: string; primitive: string; candidates: Float64Array[] } | null;
      if (batch === null) break;
      const scores = await pool.run(batch.candidates.map((candidate) => ({ problem: batch.problem, candidate })));
      const values = new Float64Array(scores.map((s) => s[0]));
      const diverged = new Uint8Array(scores.map((s) => s[1]));
      const inaccurate = new Uint8Array(scores.map((s) => s[2]));
      const p = learner.tell(values, diverged, inaccurate) as Omit<LearnProgress, "done" | "total"> | null;
      if (p) {
        const [done, total] = learner.iterations();
        onProgress({ ...p, done, total });
      }
    }
    return learner.finish();
  } catch (e) {
    if (signal?.aborted) throw new DOMException("learning cancelled", "AbortError");
    throw e;
  } finally {
    signal?.removeEventListener("abort", abort);
    learner.free();
  }
}
