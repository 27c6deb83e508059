// Experiments in the browser (method §9): the core's `ExperimentRunner` says what each work unit
// is (the healthy plans, then every case's recovery runs); plans and learning run in the pool.
// Every finished unit is stored in IndexedDB at once, so a reload (or a crash of the tab) resumes
// where the experiment was: units are deterministic, so the results are those of an
// uninterrupted run, number for number.
import { get as idbGet, set as idbSet, del as idbDel } from "idb-keyval";
import type { WorkerPool } from "./pool";
import { loadFullCore, planInPool } from "./plan";
import { driveRecovery } from "./recover";

export interface ExperimentOverrides {
  runs?: number;
  seed?: number;
  planIterations?: number;
  maxExpansions?: number;
  primitiveSeconds?: number;
  learnIterations?: number;
  particles?: number;
  rounds?: number;
}

/** What is stored per experiment (by the runner's key): its inputs and its finished units. */
export interface StoredExperiment {
  text: string;
  file: string;
  robotText: string;
  overrides: ExperimentOverrides;
  healthy: (number | null)[];
  runs: Record<number, string>;
  finished: boolean;
  /** The core's memo of the plans and re-learnings done (`ExperimentRunner.memo()`). */
  memo?: string;
}

const ACTIVE = "experiment:active";
const storeKey = (k: string) => `experiment:${k}`;

export interface ExperimentProgress {
  done: number;
  units: number;
  /** The unit under way, what it is and what it does. */
  unit: number;
  label: string;
  phase: string;
  /** Units restored from storage when this run started. */
  restored: number;
  /** The results so far (the CLI's results JSON). */
  results: string;
}

/** The experiment that was running when the page went away, if it did not finish. */
export async function activeExperiment(): Promise<StoredExperiment | null> {
  try {
    const k = await idbGet<string>(ACTIVE);
    if (!k) return null;
    const s = await idbGet<StoredExperiment>(storeKey(k));
    return s && !s.finished ? s : null;
  } catch {
    return null; // no IndexedDB: nothing persists
  }
}

async function save(key: string, s: StoredExperiment) {
  try {
    await idbSet(storeKey(key), s);
  } catch {
    // No IndexedDB (private mode): the run goes on, it just cannot resume.
  }
}

/**
 * Run (or resume) an experiment; resolves with the results JSON (as `cosmo experiment --out`
 * writes it). Finished units found in storage for the same experiment, overrides and robot are
 * restored instead of run again. `signal` stops it between units (stored units stay).
 */
export async function runExperiment(
  text: string,
  file: string,
  overrides: ExperimentOverrides,
  robotText: string,
  pool: WorkerPool,
  onProgress: (p: ExperimentProgress) => void,
  signal?: AbortSignal,
): Promise<string> {
  const { ExperimentRunner } = await loadFullCore();
  const runner = new ExperimentRunner(text, file, overrides, robotText);
  try {
    const info = runner.info() as { runs: number; cases: { name: string; failures: string }[] };
    const key = runner.key();
    let stored: StoredExperiment | undefined;
    try {
      stored = await idbGet<StoredExperiment>(storeKey(key));
    } catch {
      stored = undefined;
    }
    const s: StoredExperiment = stored ?? { text, file, robotText, overrides, healthy: new Array(info.runs).fill(null), runs: {}, finished: false };
    s.healthy.forEach((c, run) => c !== null && runner.tellHealthy(run, c));
    for (const [u, json] of Object.entries(s.runs)) runner.restoreRecovery(Number(u), json);
    if (s.memo) runner.restoreMemo(s.memo);
    const restored = runner.done();
    await save(key, s);
    try {
      await idbSet(ACTIVE, key);
    } catch {
      // nothing persists
    }
    const units = runner.units();
    const report = (unit: number, label: string, phase: string) =>
      onProgress({ done: runner.done(), units, unit, label, phase, restored, results: runner.results() });
    for (let u = 0; u < units; u++) {
      if (runner.isDone(u)) continue;
      if (signal?.aborted) throw new DOMException("experiment stopped", "AbortError");
      const cr = runner.caseRun(u);
      const label = cr ? `${info.cases[cr[0]].name} run ${cr[1]}` : `healthy run ${u}`;
      if (!cr) {
        report(u, label, "healthy plan");
        const req = runner.healthyRequest(u) as { robot: string; file: string; gaits: string; options: { iterations: number; expansions: number; seed: number; seconds: number; failures: string } };
        const planner = await planInPool(req.robot, req.file, req.gaits, req.options, pool, (_, p) => report(u, label, `healthy plan ${p.done}/${p.total}`), signal);
        const [done, total] = planner.iterations();
        const c = planner.coverage();
        planner.free();
        if (signal?.aborted || done < total) throw new DOMException("experiment stopped", "AbortError");
        runner.tellHealthy(u, c);
        s.healthy[u] = c;
      } else {
        const rec = runner.recovery(u);
        try {
          await driveRecovery(rec, pool, {
            onRequest: (r) => report(u, label, r.type === "learn" ? `re-learning (round ${r.round}${r.detached ? ", detached" : ""})` : "planning"),
          }, signal);
          s.runs[u] = runner.tellRecovery(u, rec);
          s.memo = runner.memo();
        } finally {
          rec.free();
        }
      }
      await save(key, s);
      report(u, label, "done");
    }
    s.finished = true;
    await save(key, s);
    try {
      await idbDel(ACTIVE);
    } catch {
      // nothing persists
    }
    return runner.results();
  } finally {
    runner.free();
  }
}

/** Forget the experiment that was running (it will not resume on reload). */
export async function forgetActive() {
  try {
    await idbDel(ACTIVE);
  } catch {
    // nothing persists
  }
}
