// Recovery (A5) in the browser: the core's `RecoveryRun` (the state machine `cosmo recover` runs)
// says what it needs next, a plan or a learning run, with their exact options; plans run in the
// pool through `planInPool`, learning through `learnInPool`. Same options, same steps.
import type { WorkerPool } from "./pool";
import { knownCoverage, loadFullCore, planInPool, type PlanOptions, type PlanProgress } from "./plan";
import { learnInPool, type LearnOptions, type LearnProgress } from "./learn";

export interface RecoverOptions {
  failures: string;
  threshold?: number;
  seed: number;
  planIterations: number;
  expansions: number;
  seconds: number;
  learnIterations: number;
  particles: number;
  rounds: number;
  healthyRuns?: number;
  marginPercent?: number;
  alwaysDetach?: boolean;
}

export type RecoverRequest =
  | { type: "plan"; phase: "healthy" | "plan"; robot: string; file: string; gaits: string; options: PlanOptions }
  | { type: "learn"; robot: string; file: string; round: number; detached: boolean; options: LearnOptions };

export interface RecoverEvents {
  /** A request starts, with the steps so far: they can hold steps no request was made for
   * since the last result (a plan the core's memo answered, the detachment after it). */
  onRequest?: (r: RecoverRequest, steps: RecoveryStep[]) => void;
  /** A request's result came back (coverage of a plan; gait text of a learning run). */
  onResult?: (r: RecoverRequest, result: number | string, steps: RecoveryStep[], current: CurrentRobot) => void;
  onPlanProgress?: (p: PlanProgress) => void;
  /** A plan asked for was run before in this tab with the same inputs: its coverage is reused. */
  onReused?: (coverage: number) => void;
  onLearnProgress?: (p: LearnProgress) => void;
}

export type RecoveryStep =
  | { step: "plan"; detached: boolean; round: number; coverage_percent: number }
  | { step: "relearn"; detached: boolean; round: number }
  | { step: "detach"; modules_before: number; modules_after: number; fates: unknown[] };

export interface CurrentRobot {
  robot: string;
  name: string;
  modules: number;
  failures: string;
}

type RecoveryRun = InstanceType<Awaited<ReturnType<typeof loadFullCore>>["RecoveryRun"]>;

/** Run A5 for a robot file's robot from its healthy gaits; resolves with the report's JSON
 * text (as `cosmo recover --json` writes it). `signal` cancels (an AbortError). */
export async function recoverInPool(
  robotText: string,
  file: string,
  gaitText: string,
  options: RecoverOptions,
  pool: WorkerPool,
  events: RecoverEvents = {},
  signal?: AbortSignal,
): Promise<string> {
  const { RecoveryRun } = await loadFullCore();
  const rec = new RecoveryRun(robotText, file, gaitText, options);
  try {
    await driveRecovery(rec, pool, events, signal);
    return rec.finish();
  } finally {
    rec.free();
  }
}

/** Answer a recovery's requests until it is done (then `finish` it, or hand it on). It asks
 * only for new work: plans and learning runs done before with the same inputs (by this
 * recovery, or by another of its experiment) are answered by the core's memo. */
export async function driveRecovery(
  rec: RecoveryRun,
  pool: WorkerPool,
  events: RecoverEvents = {},
  signal?: AbortSignal,
): Promise<void> {
  for (;;) {
    if (signal?.aborted) throw new DOMException("recovery cancelled", "AbortError");
    const req = rec.ask() as RecoverRequest | null;
    if (req === null) return;
    events.onRequest?.(req, rec.steps() as RecoveryStep[]);
    let result: number | string;
    const known = req.type === "plan" ? await knownCoverage(req.robot, req.file, req.gaits, req.options) : null;
    if (known !== null) {
      events.onReused?.(known);
      result = known;
    } else if (req.type === "plan") {
      const planner = await planInPool(req.robot, req.file, req.gaits, req.options, pool, (_, p) => events.onPlanProgress?.(p), signal);
      const [done, total] = planner.iterations();
      const coverage = planner.coverage();
      planner.free();
      if (signal?.aborted || done < total) throw new DOMException("recovery cancelled", "AbortError");
      result = coverage;
    } else {
      result = await learnInPool(req.robot, req.file, req.options, pool, (p) => events.onLearnProgress?.(p), signal);
    }
    if (req.type === "plan") rec.tellPlan(result as number);
    else rec.tellLearned(result as string);
    events.onResult?.(req, result, rec.steps() as RecoveryStep[], rec.current() as CurrentRobot);
  }
}
