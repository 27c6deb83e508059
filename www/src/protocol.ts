// The message protocol between the page and its workers. Every message carries the protocol
// version; a worker or page that receives another version reports an error instead of guessing.

export const PROTOCOL_VERSION = 1;

export type Primitive = "forward" | "backward" | "left" | "right";

/** Where a robot comes from: a shipped robot by name, or a robot file's text. */
export type RobotSource =
  | { kind: "shipped"; name: string }
  | { kind: "text"; text: string; file: string };

/** Page → simulation worker. */
export type ToSim =
  | { v: 1; type: "hello" }
  | {
      v: 1;
      type: "load";
      robot: RobotSource;
      /** Gait file text (JSON); empty for the shipped gaits of a shipped robot, else the default wave. */
      gait: string;
      primitive: Primitive;
      /** "3:fix,5:free" */
      failures: string;
      /** When the failures happen (s); 0: from the start. */
      failAtS: number;
    }
  | { v: 1; type: "primitive"; primitive: Primitive }
  /** Break a module of the running robot now, or mend it ("healthy"): the robot goes on. */
  | { v: 1; type: "failure"; module: number; kind: "fix" | "free" | "healthy" }
  /** Validate a robot file's text (the editor, as the user types). */
  | { v: 1; type: "check"; text: string; file: string }
  /** Edit a robot file's text from the grid: add a module in a ground cell, remove or turn one. */
  | { v: 1; type: "edit"; text: string; edit: GridEdit }
  /** The size of the failure space (E2.2) of a robot of `modules` modules. */
  | { v: 1; type: "space"; modules: number; maxBroken: number }
  | { v: 1; type: "pause"; paused: boolean }
  /** Replay a planned path from the start (the plan's robot, gaits, failures and T_prim),
   * recording every half's pose about every `frameSeconds` of simulated time. */
  | {
      v: 1;
      type: "replay";
      id: number;
      robotText: string;
      file: string;
      gait: string;
      options: { seconds: number; failures: string };
      primitives: string[];
      frameSeconds: number;
    };

/** A grid editor's edit of a robot file (the core edits the text). */
export type GridEdit = { op: "add"; x: number; y: number } | { op: "remove"; id: string } | { op: "rotate"; id: string };

/** A `module` line of a robot file as the core reads it on its own (line from 1). */
export interface ModuleLine {
  line: number;
  id: string;
  x: number;
  y: number;
  z: number;
  orientation: string;
}

/** A recorded replay: poses frame after frame, each frame's time, each primitive's first frame,
 * and where it ended (with the pose hash, to check against the planned vertex). */
export interface ReplayData {
  poses: Float32Array;
  poseFloats: number;
  times: Float64Array;
  primitiveStarts: number[];
  end: { primitives: string[]; position: [number, number]; pose_hash: string; diverged: boolean };
}

/** What the page needs to draw a robot. */
export interface RobotInfo {
  name: string;
  modules: number;
  /** Each module's label in the robot file, in module order. */
  labels: string[];
  /** Module edge, metres (one grid unit). */
  moduleSize: number;
  /** For half A then B: two boxes each as [cx, cy, cz, hx, hy, hz] in metres, module frame. */
  halfGeometry: number[];
  /** Per module: "healthy", "fixed", "free" or "locked". */
  hingeStates: string[];
  /** Whether shipped gaits drive it (else the default travelling wave). */
  shippedGaits: boolean;
  /** The gait file text driving it ("" for the default travelling wave). */
  gait: string;
  /** The primitives it has (line-shaped robots: forward and backward). */
  primitives: string[];
  /** The robot file's text (for the editor). */
  text: string;
}

/** Simulation worker → page. */
export type FromSim =
  | { v: 1; type: "ready"; robots: string[] }
  | { v: 1; type: "loaded"; robot: RobotInfo }
  | {
      v: 1;
      type: "frame";
      /** 7 floats per half (x, y, z m; qx, qy, qz, qw), module order, A then B. */
      poses: Float32Array;
      time: number;
      /** Centre of mass, units. */
      position: [number, number];
      progress: number;
      /** Per module [actual, commanded] hinge angle, radians, flattened. */
      hinges: Float64Array;
      /** The hinge states, when they changed (a failure at a chosen second happened). */
      states?: string[];
    }
  /** A checked text: its error (null: a valid robot) and the module lines that read on their own. */
  | { v: 1; type: "checked"; text: string; error: { line: number; message: string; text: string } | null; modules: ModuleLine[] }
  /** An edited text (the grid's edit, made by the core). */
  | { v: 1; type: "edited"; text: string }
  /** Failure-space sizes for one kind (fix) and two kinds (fix, free), decimal strings. */
  | { v: 1; type: "space"; modules: number; maxBroken: number; oneKind: string; twoKinds: string }
  | { v: 1; type: "replayed"; id: number; replay: ReplayData }
  | { v: 1; type: "error"; message: string; replay?: number };

export function isCurrent(m: { v?: unknown }): boolean {
  return m.v === PROTOCOL_VERSION;
}

/** A pool task: score one gait vector for a fitness problem (learning), or simulate one
 * primitive of a plan from a vertex's snapshot bytes (planning). */
export type PoolTask =
  | { kind: "evaluate"; problem: string; candidate: Float64Array }
  | { kind: "propagate"; problem: string; primitive: number; snapshot: Uint8Array };

/** A propagated state: the snapshot's bytes, the robot's position and its pose hash (hex). */
export interface WireState {
  snapshot: Uint8Array;
  x: number;
  y: number;
  hash: string;
}

/** Page → pool worker: one task. */
export type ToEval = { v: 1; type: "task"; task: number; job: PoolTask };

/** Pool worker → page. An evaluation's result is [value, diverged 1/0, inaccurate 1/0]; a
 * propagation's is the state, or null where the simulation diverged. */
export type FromEval =
  | { v: 1; type: "ready" }
  | { v: 1; type: "done"; task: number; result: [number, number, number] | WireState | null }
  | { v: 1; type: "error"; task: number | null; message: string };

/** Page → demo worker: call one of the core's demo functions with its arguments. */
export type ToDemo = { v: 1; type: "call"; id: number; fn: "basicRrt" | "diffDrive" | "psoAckley" | "ackleyGrid" | "shippedMapText" | "mapSketch" | "mapSetStart" | "mapSetGoal" | "mapAddObstacle"; args: unknown[] };
/** Demo worker → page: the call's result, or its error. */
export type FromDemo =
  | { v: 1; type: "ready" }
  | { v: 1; type: "result"; id: number; value: unknown }
  | { v: 1; type: "error"; id: number; message: string };
