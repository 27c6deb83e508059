// Types of the node API (index.js).

export type Primitive = "forward" | "backward" | "left" | "right";

export declare class Robot {
  /** Parse a robot file's text; throws "FILE:LINE: message" for a malformed one. */
  constructor(text: string, file: string);
  readonly text: string;
  readonly file: string;
  readonly name: string;
  readonly modules: number;
}

export interface SimulateOptions {
  /** A gait file's text (JSON); absent for the default travelling wave. */
  gait?: string;
  primitive?: Primitive;
  /** Simulated seconds (default 15). */
  seconds?: number;
  /** Broken modules, "3:fix,5:free". */
  failures?: string;
  /** When they break, seconds (default 0: from the start). */
  failAtS?: number;
}

/** The report of `cosmo simulate --json`. */
export interface SimulationReport {
  robot: string;
  primitive: Primitive;
  default_gait: boolean;
  gait: number[];
  failures: string;
  seconds: number;
  steps: number;
  dt_s: number;
  start: [number, number];
  position: [number, number];
  displacement: [number, number];
  progress: number;
  diverged: boolean;
  trajectory_hash: string;
  [more: string]: unknown;
}

export interface LearnOptions {
  /** Default: every primitive the robot has. */
  primitives?: Primitive[];
  optimizer?: "pso" | "cmaes";
  /** Swarm size or population (default 20). */
  particles?: number;
  /** Per primitive (default 200). */
  iterations?: number;
  seed?: number;
  /** T_sim, seconds (default 15). */
  seconds?: number;
  failures?: string;
  maxHingeSeparationMm?: number;
  /** A gait file's text to warm-start from. */
  warmStart?: string;
  /** The physics to learn with, as a gait file's `learning.physics` records it (default: the default physics). */
  physics?: Record<string, unknown>;
}

export interface LearnProgress {
  primitive: Primitive;
  iteration: number;
  iterations: number;
  best: number;
  mean: number;
  evaluations: number;
}

export function shippedRobots(): string[];
export function loadRobot(nameOrPath: string): Robot;
export function parseRobot(text: string, file?: string): Robot;
export function shippedGaits(name: string): string | undefined;
export function simulate(robot: Robot, options?: SimulateOptions): SimulationReport;
/** The gait file text `cosmo learn` writes for the same options. */
export function learn(robot: Robot, options?: LearnOptions, onProgress?: (p: LearnProgress) => void): string;
export interface PlanOptions {
  /** RRT iterations (default 300). */
  iterations?: number;
  /** Chained expansions per iteration (default 10). */
  expansions?: number;
  seed?: number;
  /** T_prim, seconds (default 15). */
  seconds?: number;
  failures?: string;
  /** The physics to plan with (default: what the gait file records it was learned with). */
  physics?: Record<string, unknown>;
  /** A goal point (units): the report's path leads to the vertex nearest it. */
  goal?: [number, number];
}

/** The plan file `cosmo plan --out` writes (without its timings), which `cosmo replay` replays. */
export interface PlanReport {
  robot: string;
  /** What it was planned from: the robot's text and its gait file. */
  inputs: { robot_text: string; gait: Record<string, unknown> };
  coverage_percent: number;
  vertices: { x: number; y: number; parent: number | null; primitive: Primitive | null; iteration: number; pose_hash: string }[];
  edges: { from: number; to: number; primitive: Primitive }[];
  path: { goal: [number, number]; vertex: number; end: [number, number]; distance: number; primitives: Primitive[]; vertices: number[] } | null;
  [more: string]: unknown;
}

export interface RecoverOptions {
  failures: string;
  /** Percent; default: 2 points under the lowest of `healthyRuns` healthy plans. */
  threshold?: number;
  seed?: number;
  planIterations?: number;
  expansions?: number;
  seconds?: number;
  learnIterations?: number;
  particles?: number;
  rounds?: number;
  healthyRuns?: number;
  marginPercent?: number;
  alwaysDetach?: boolean;
}

/** The plan `cosmo plan` makes for the same options, tree bit for bit. */
export function plan(robot: Robot | { text: string; file: string }, gaitText: string, options?: PlanOptions, onIteration?: (p: { done: number; total: number; vertices: number; coverage: number }) => void): PlanReport;
/** The recovery file `cosmo recover --json` writes for the same options: the report with its inputs (`cosmo recover --rerun` runs it again). */
export function recover(robot: Robot, gaitText: string, options: RecoverOptions): RecoveryFile;

/** The recovery file `cosmo recover --json` writes: the report with its inputs. */
export interface RecoveryFile {
  outcome: "healthy_enough" | "recovered_by_relearning" | "recovered_by_detaching" | "not_recovered";
  /** Every plan's coverage and every re-learning, in order. */
  steps: unknown[];
  inputs: { robot_text: string; gait: unknown; options: RecoverOptions; physics: unknown };
  [more: string]: unknown;
}
export function failureSpaceSize(modules: number, maxBroken: number, kinds?: ("fix" | "free")[]): bigint;
