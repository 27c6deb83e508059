// The simulation worker: one wasm instance running the robot the page shows, stepped in real
// time, its poses posted once per frame (the page never simulates).
import init, {
  LiveSim,
  failureSpaceSize,
  halfGeometry,
  robotAddModule,
  robotError,
  robotModules,
  robotRemoveModule,
  robotRotateModule,
  moduleSize,
  replayFrames,
  shippedGaitText,
  shippedRobotText,
  shippedRobots,
} from "../pkg/cosmo.js";
import { isCurrent, PROTOCOL_VERSION, type FromSim, type ModuleLine, type ReplayData, type ToSim } from "./protocol";

const post = (m: FromSim, transfer: Transferable[] = []) =>
  (self as unknown as Worker).postMessage(m, transfer);
const fail = (e: unknown) =>
  post({ v: PROTOCOL_VERSION, type: "error", message: e instanceof Error ? e.message : String(e) });

let sim: LiveSim | null = null;
let paused = false;
let clock = { wall: 0, sim: 0 };
/** At most this much simulated time per tick, so a slow machine slows the robot, not the page. */
const MAX_LAG_S = 0.1;

let lastStates = "";
function postFrame(sim: LiveSim) {
  const states = sim.hingeStates();
  const key = states.join(",");
  const changed = key !== lastStates;
  lastStates = key;
  const n = sim.modules();
  const hinges = new Float64Array(2 * n);
  for (let m = 0; m < n; m++) hinges.set(sim.hinge(m), 2 * m);
  const poses = sim.halfPoses();
  const p = sim.position();
  post(
    {
      v: PROTOCOL_VERSION,
      type: "frame",
      poses,
      time: sim.time(),
      position: [p[0], p[1]],
      progress: sim.progress(),
      hinges,
      ...(changed ? { states } : {}),
    },
    [poses.buffer, hinges.buffer],
  );
}

function tick() {
  if (sim && !paused) {
    try {
      const now = performance.now() / 1000;
      let behind = clock.sim + (now - clock.wall) - sim.time();
      if (behind > MAX_LAG_S) {
        // This machine cannot keep up: the robot slows down, the page stays live.
        clock = { wall: now - MAX_LAG_S, sim: sim.time() };
        behind = MAX_LAG_S;
      }
      const steps = Math.floor(behind / sim.dt());
      if (steps > 0) sim.advance(steps);
      postFrame(sim);
    } catch (e) {
      fail(e);
      sim = null;
    }
  }
  setTimeout(tick, 1000 / 60);
}

function load(m: Extract<ToSim, { type: "load" }>) {
  let text: string;
  let file: string;
  let gait = m.gait;
  let shipped = false;
  if (m.robot.kind === "shipped") {
    const t = shippedRobotText(m.robot.name);
    if (t === undefined) throw new Error(`no shipped robot named '${m.robot.name}'`);
    text = t;
    file = `robots/${m.robot.name}.robot`;
    if (!gait) {
      gait = shippedGaitText(m.robot.name) ?? "";
      shipped = gait !== "";
    }
  } else {
    text = m.robot.text;
    file = m.robot.file;
  }
  const next = new LiveSim(text, file, {
    gait,
    primitive: m.primitive,
    failures: m.failures,
    failAtS: m.failAtS,
  });
  sim?.free();
  sim = next;
  clock = { wall: performance.now() / 1000, sim: 0 };
  postLoaded(next, file, text, shipped, gait);
  postFrame(next);
}

function postLoaded(next: LiveSim, file: string, text: string, shipped: boolean, gait: string) {
  post({
    v: PROTOCOL_VERSION,
    type: "loaded",
    robot: {
      name: file,
      modules: next.modules(),
      labels: next.labels(),
      moduleSize: moduleSize(),
      halfGeometry: Array.from(halfGeometry()),
      hingeStates: next.hingeStates(),
      shippedGaits: shipped,
      gait,
      primitives: next.primitives(),
      text,
    },
  });
}

self.onmessage = (e: MessageEvent<ToSim>) => {
  const m = e.data;
  if (!isCurrent(m)) {
    fail(`protocol version ${String((m as { v?: unknown }).v)}, expected ${PROTOCOL_VERSION}`);
    return;
  }
  try {
    switch (m.type) {
      case "hello":
        post({ v: PROTOCOL_VERSION, type: "ready", robots: shippedRobots() });
        break;
      case "load":
        load(m);
        break;
      case "primitive":
        sim?.setPrimitive(m.primitive);
        break;
      case "failure":
        if (!sim) break;
        sim.setFailure(m.module, m.kind);
        postFrame(sim); // shown at once, paused or not
        break;
      case "check":
        post({ v: PROTOCOL_VERSION, type: "checked", text: m.text, error: robotError(m.text, m.file) ?? null, modules: robotModules(m.text) as ModuleLine[] });
        break;
      case "edit": {
        const g = m.edit;
        const text = g.op === "add" ? robotAddModule(m.text, g.x, g.y) : g.op === "remove" ? robotRemoveModule(m.text, g.id) : robotRotateModule(m.text, g.id);
        post({ v: PROTOCOL_VERSION, type: "edited", text });
        break;
      }
      case "space":
        post({
          v: PROTOCOL_VERSION,
          type: "space",
          modules: m.modules,
          maxBroken: m.maxBroken,
          oneKind: failureSpaceSize(m.modules, m.maxBroken, false),
          twoKinds: failureSpaceSize(m.modules, m.maxBroken, true),
        });
        break;
      case "replay":
        try {
          const r = replayFrames(m.robotText, m.file, m.gait, m.options, m.primitives, m.frameSeconds) as ReplayData;
          post({ v: PROTOCOL_VERSION, type: "replayed", id: m.id, replay: r }, [r.poses.buffer as ArrayBuffer, r.times.buffer as ArrayBuffer]);
        } catch (e) {
          post({ v: PROTOCOL_VERSION, type: "error", message: e instanceof Error ? e.message : String(e), replay: m.id });
        }
        // The live robot goes on from where it was, not from where the replay took the time.
        if (sim) clock = { wall: performance.now() / 1000, sim: sim.time() };
        break;
      case "pause":
        paused = m.paused;
        if (!paused && sim) clock = { wall: performance.now() / 1000, sim: sim.time() };
        break;
    }
  } catch (e) {
    fail(e);
  }
};

init().then(() => {
  post({ v: PROTOCOL_VERSION, type: "ready", robots: shippedRobots() });
  tick();
}, fail);
