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
/** Options of a route (method §11); every field but `goal` may be left out. */
export interface RouteOptions {
  /** The goal [x, y], units (default [30, 0]). */
  goal?: [number, number];
  /** The goal's radius, units (default 3). */
  radius?: number;
  /** RRT iterations per plan (default 300); each plan stops once a vertex is within the radius. */
  iterations?: number;
  /** Chained expansions per iteration (default 10). */
  expansions?: number;
  /** Probability of sampling the goal (default 0.2). */
  goalBias?: number;
  /** Seed of the plans (plan k: seed + k) and of the world's noise (default 0). */
  seed?: number;
  /** T_prim, seconds (default 15). */
  seconds?: number;
  /** The walking world: "friction=0.8,servo-gain=0.9,noise=0.02" (default: the model). */
  world?: string;
  /** Modules that break in the walking world only, "3:fix". */
  failures?: string;
  /** When they break, seconds of the walk (default 0). */
  failAt?: number;
  /** Off-path tolerance before a re-plan, units (default 3). */
  tolerance?: number;
  /** Re-plans before giving up (default 10). */
  maxReplans?: number;
  /** Primitives walked before giving up (default 40). */
  maxPrimitives?: number;
  /** Whether the robot watches its servos for failures (default true). */
  detector?: boolean;
  /** The model's physics (default: what the gait file records it was learned with). */
  physics?: object;
}

/** What a route did: `cosmo route --json`'s report. */
export interface RouteReport {
  robot: string;
  goal: [number, number];
  radius: number;
  world: { friction: number; servo_gain: number; noise_rad: number };
  failures: string;
  fail_at_s: number;
  seed: number;
  reached: boolean;
  /** Why not, when not: {reason: "no_progress" | "replans" | "primitives" | "diverged" | "out_of_area" | "cancelled", ...}. */
  not_reached: { reason: string; [k: string]: unknown } | null;
  time_s: number;
  end: [number, number];
  distance: number;
  plans: { why: "start" | "drift" | "detection" | "path_ended"; time_s: number; from: [number, number]; model_failures: string; gaits: "healthy" | "library" | "relearned"; iterations: number; vertices: number; reached_goal: boolean; path: [number, number][]; primitives: string[] }[];
  legs: { primitive: string; plan: number; start_s: number; end_s: number; end: [number, number]; planned: [number, number]; deviation: number }[];
  walked: [number, number][];
  detections: { detection: { module: number; kind: "fix" | "free"; time_s: number }; correct: boolean; delay_s: number | null }[];
}

/** The route `cosmo route --json` walks for the same options, bit for bit. */
export function route(robot: Robot | { text: string; file: string }, gaitText: string, options?: RouteOptions): RouteReport;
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
