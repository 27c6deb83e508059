// The page: renders what the simulation worker sends and turns clicks and keys into messages.
// It never simulates: the core runs in the worker (src/sim-worker.ts).
import { View } from "./view";
import { isCurrent, PROTOCOL_VERSION, type FromSim, type Primitive, type RobotInfo, type ToSim } from "./protocol";
import { readState, writeState, type AppState } from "./state";
import { WorkerPool } from "./pool";
import { learnInPool, type LearnOptions } from "./learn";
import { ConvergencePlot, HingePlot } from "./plots";
import { drawGrid } from "./grid-editor";
import { get as idbGet, set as idbSet, del as idbDel } from "idb-keyval";
import { planInPool, type Planner, type PlanOptions } from "./plan";
import { PRIMITIVE_COLOURS, TopView } from "./topview";
import type { ReplayData } from "./protocol";
import { recoverInPool, type RecoverOptions, type RecoveryStep } from "./recover";
import { timeline } from "./timeline";
import { downloadPng, downloadSvg } from "./boxplot";
import { saveBlob } from "./download";

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const params = new URLSearchParams(location.search);
if (params.get("embed") === "1") document.body.classList.add("embed");

const view = new View($("view"));
const state: AppState = readState(location.search);
let robot: RobotInfo | null = null;
let lastFrame: Extract<FromSim, { type: "frame" }> | null = null;
let paused = false;
/** When the first simulated frame arrived (ms since navigation started): the page is live. */
let firstFrameAt: number | null = null;
/** A gait file the user learned or uploaded for the robot shown; null: its shipped gaits. */
let gait: { text: string; source: string } | null = null;
/** The gait before an upload, restored if the upload does not load. */
let gaitBefore: { text: string; source: string } | null | undefined;

const worker = new Worker(new URL("./sim-worker.ts", import.meta.url), { type: "module" });
const send = (m: ToSim) => worker.postMessage(m);

function showError(text: string | null) {
  const e = $("error");
  e.hidden = text === null;
  e.textContent = text ?? ""; // text, never HTML
}

/** A robot file being loaded: it becomes the state's robot only once the worker built it. */
let pending: { text: string; file: string } | null = null;

function load() {
  const text = pending ?? (state.robotText !== null ? { text: state.robotText, file: state.robotFile } : null);
  send({
    v: PROTOCOL_VERSION,
    type: "load",
    robot: text ? { kind: "text", ...text } : { kind: "shipped", name: state.robot },
    gait: gait?.text ?? "",
    primitive: state.primitive,
    failures: failureText(),
    failAtS: state.failAtS,
  });
}

function failureText(): string {
  return [...state.failures.entries()]
    .sort((a, b) => a[0] - b[0])
    .map(([m, k]) => `${m}:${k}`)
    .join(",");
}

function syncUrl() {
  history.replaceState(null, "", `${location.pathname}${writeState(state)}`);
}

function setPrimitive(p: Primitive) {
  state.primitive = p;
  for (const b of document.querySelectorAll<HTMLButtonElement>("[data-primitive]"))
    b.classList.toggle("active", b.dataset.primitive === p);
  send({ v: PROTOCOL_VERSION, type: "primitive", primitive: p });
  syncUrl();
}

worker.onmessage = (e: MessageEvent<FromSim>) => {
  const m = e.data;
  if (!isCurrent(m)) return showError(`worker speaks protocol ${String(m.v)}, page ${PROTOCOL_VERSION}`);
  switch (m.type) {
    case "ready": {
      const sel = $<HTMLSelectElement>("robot");
      sel.replaceChildren(
        ...m.robots.map((n) => {
          const o = document.createElement("option");
          o.value = o.textContent = n;
          return o;
        }),
      );
      if (!m.robots.includes(state.robot)) state.robot = "cross";
      sel.value = state.robot;
      void restoreGait().then(load);
      break;
    }
    case "loaded":
      gaitBefore = undefined;
      if (pending) {
        state.robotText = pending.text;
        state.robotFile = pending.file;
        pending = null;
      }
      robot = m.robot;
      clearPlan();
      showError(null);
      view.setRobot(m.robot);
      $<HTMLTextAreaElement>("editor").value = m.robot.text;
      checkEditor();
      updateFailurePanel();
      updateLearnPanel();
      setPrimitive(state.primitive);
      break;
    case "frame": {
      firstFrameAt ??= performance.now();
      lastFrame = m;
      if (m.states && robot) {
        robot.hingeStates = m.states;
        view.setStates(m.states);
      }
      if (!replay) view.setPoses(m.poses);
      const h = Number($<HTMLSelectElement>("hinge-module").value) || 0;
      hingePlot.push(m.time, m.hinges[2 * h], m.hinges[2 * h + 1]);
      break;
    }
    case "checked": {
      const box = $<HTMLTextAreaElement>("editor");
      box.classList.toggle("invalid", m.error !== null);
      $("editor-error").textContent = m.error ? `line ${m.error.line}: ${m.error.message}` : "";
      ($("apply") as HTMLButtonElement).disabled = m.error !== null || box.value === robot?.text;
      if (applyWhenValid && m.error === null && box.value !== robot?.text) {
        applyWhenValid = false;
        useRobotText(box.value, state.robotFile);
      }
      break;
    }
    case "space":
      $("space").textContent =
        `Failure space (E2.2), up to ${m.maxBroken} broken of ${m.modules} modules: ` +
        `${BigInt(m.oneKind).toLocaleString("en")} states with one kind, ` +
        `${BigInt(m.twoKinds).toLocaleString("en")} with fix and free.`;
      break;
    case "replayed":
      if (m.id === replayId) startReplay(m.replay);
      break;
    case "error":
      if (m.replay !== undefined) {
        $("plan-path").textContent = `replay failed: ${m.message}`;
        break;
      }
      // A robot or gait that failed to load leaves the one shown running.
      if (gaitBefore !== undefined) gait = gaitBefore;
      gaitBefore = undefined;
      if (pending) state.failures = pendingFailures;
      pending = null;
      showError(m.message);
      break;
  }
};
let pendingFailures = new Map<number, "fix" | "free">();
worker.onerror = (e) => showError(`the simulation worker failed: ${e.message}`);

function updateFailurePanel() {
  if (!robot) return;
  $("failures").textContent = state.failures.size
    ? [...state.failures.entries()].map(([m, k]) => `module ${m}: ${k === "fix" ? "fix-joint" : "free-joint"}`).join("; ")
    : "none";
  send({ v: PROTOCOL_VERSION, type: "space", modules: robot.modules, maxBroken: 3 });
}

// Failures: click a module to cycle healthy → fix-joint → free-joint.
let down: [number, number] | null = null;
view.renderer.domElement.addEventListener("pointerdown", (e) => (down = [e.clientX, e.clientY]));
view.renderer.domElement.addEventListener("pointerup", (e) => {
  if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return; // a drag orbits
  const m = view.pick(e.clientX, e.clientY);
  if (m === null) {
    // The ground: a goal for the plan shown.
    const g = view.groundPoint(e.clientX, e.clientY);
    if (g && planner && !planning) setGoal(g);
    return;
  }
  if (planning) return; // the plan is of this robot as it is
  const now = state.failures.get(m);
  if (now === undefined) state.failures.set(m, "fix");
  else if (now === "fix") state.failures.set(m, "free");
  else state.failures.delete(m);
  syncUrl();
  load();
});
$("heal").addEventListener("click", () => {
  state.failures.clear();
  syncUrl();
  load();
});
$<HTMLInputElement>("fail-at").value = String(state.failAtS);
$<HTMLInputElement>("seed").value = String(state.seed);
$<HTMLInputElement>("seed").addEventListener("change", (e) => {
  const v = Number((e.target as HTMLInputElement).value);
  state.seed = Number.isSafeInteger(v) && v >= 0 ? v : 0;
  syncUrl();
});
$<HTMLInputElement>("fail-at").addEventListener("change", (e) => {
  const v = Number((e.target as HTMLInputElement).value);
  state.failAtS = Number.isFinite(v) && v >= 0 ? v : 0;
  syncUrl();
  load();
});

// Robot picker, primitives (buttons and arrow keys), pause, follow camera, link.
$<HTMLSelectElement>("robot").addEventListener("change", (e) => {
  state.robot = (e.target as HTMLSelectElement).value;
  state.robotText = null;
  state.failures.clear();
  syncUrl();
  void restoreGait().then(load);
});
for (const b of document.querySelectorAll<HTMLButtonElement>("[data-primitive]"))
  b.addEventListener("click", () => setPrimitive(b.dataset.primitive as Primitive));
const KEYS: Record<string, Primitive> = { ArrowUp: "forward", ArrowDown: "backward", ArrowLeft: "left", ArrowRight: "right" };
window.addEventListener("keydown", (e) => {
  if (e.target instanceof HTMLTextAreaElement || e.target instanceof HTMLInputElement) return;
  const p = KEYS[e.key];
  if (p) {
    e.preventDefault();
    setPrimitive(p);
  }
});
$("pause").addEventListener("click", () => {
  paused = !paused;
  $("pause").textContent = paused ? "run" : "pause";
  send({ v: PROTOCOL_VERSION, type: "pause", paused });
});
$<HTMLInputElement>("follow").addEventListener("change", (e) => (view.follow = (e.target as HTMLInputElement).checked));
view.controls.addEventListener("start", () => ($<HTMLInputElement>("follow").checked = false));
$("copy-link").addEventListener("click", () => {
  void navigator.clipboard?.writeText(location.href).then(
    () => ($("copy-link").textContent = "copied"),
    () => showError("the clipboard is not available here; copy the address bar"),
  );
});

// Your own robot: the editor validates as you type; files load by picker or drag and drop.
let checkTimer = 0;
/** Apply the editor's text as soon as it is valid (grid edits do). */
let applyWhenValid = false;
function checkEditor() {
  const text = $<HTMLTextAreaElement>("editor").value;
  drawGrid($("grid"), text, () => $<HTMLInputElement>("grid-rotate").checked, (edited) => {
    $<HTMLTextAreaElement>("editor").value = edited;
    applyWhenValid = true;
    checkEditor();
  });
  send({ v: PROTOCOL_VERSION, type: "check", text, file: state.robotFile });
}
$("editor").addEventListener("input", () => {
  applyWhenValid = false;
  clearTimeout(checkTimer);
  checkTimer = window.setTimeout(checkEditor, 150);
});
$("apply").addEventListener("click", () => useRobotText($<HTMLTextAreaElement>("editor").value, state.robotFile));
function useRobotText(text: string, file: string) {
  pending = { text, file };
  pendingFailures = new Map(state.failures);
  state.failures.clear();
  $<HTMLTextAreaElement>("editor").value = text;
  syncUrl();
  load();
}
async function readFile(f: File) {
  const text = await f.text();
  // Loading shows the robot if it is valid, else its error at its line (from the worker).
  useRobotText(text, f.name);
  send({ v: PROTOCOL_VERSION, type: "check", text, file: f.name });
}
$<HTMLInputElement>("upload").addEventListener("change", (e) => {
  const f = (e.target as HTMLInputElement).files?.[0];
  if (f) void readFile(f);
});
window.addEventListener("dragover", (e) => {
  e.preventDefault();
  document.body.classList.add("dragging");
});
window.addEventListener("dragleave", () => document.body.classList.remove("dragging"));
window.addEventListener("drop", (e) => {
  e.preventDefault();
  document.body.classList.remove("dragging");
  const f = e.dataTransfer?.files[0];
  if (f) void readFile(f);
});

// Learning: the optimiser here, evaluations in a pool of workers; the result drives the robot.
const pool = new WorkerPool(WorkerPool.defaultSize(), () => new Worker(new URL("./eval-worker.ts", import.meta.url), { type: "module" }));
$("pool-size").textContent = `${pool.size} workers`;
const convergence = new ConvergencePlot($("convergence"));
const hingePlot = new HingePlot($("hinge-plot"));
let learning: AbortController | null = null;
let lastLearned: string | null = null;
$("conv-svg").addEventListener("click", () => convergence.download("svg"));
$("conv-png").addEventListener("click", () => convergence.download("png"));
$("hinge-svg").addEventListener("click", () => hingePlot.download("svg", Number($<HTMLSelectElement>("hinge-module").value) || 0));
$("hinge-png").addEventListener("click", () => hingePlot.download("png", Number($<HTMLSelectElement>("hinge-module").value) || 0));

/** The key gaits are kept under in IndexedDB: the robot and its failures. */
const gaitKey = () => `gait:${state.robotText !== null ? state.robotFile : state.robot}:${failureText()}`;

async function restoreGait() {
  gait = null;
  try {
    const text = await idbGet<string>(gaitKey());
    if (typeof text === "string") gait = { text, source: "learned here (kept in this browser)" };
  } catch {
    // No IndexedDB (private mode): gaits just do not persist.
  }
}

function updateLearnPanel() {
  if (!robot) return;
  for (const box of document.querySelectorAll<HTMLInputElement>('input[name="prim"]')) {
    box.disabled = !robot.primitives.includes(box.value);
    if (box.disabled) box.checked = false;
  }
  for (const b of document.querySelectorAll<HTMLButtonElement>("[data-primitive]"))
    b.disabled = !robot.primitives.includes(b.dataset.primitive!);
  $("gait-source").textContent = gait ? gait.source : robot.shippedGaits ? "shipped gaits" : "default wave";
  ($("gait-download") as HTMLButtonElement).disabled = robot.gait === "";
  const sel = $<HTMLSelectElement>("hinge-module");
  const keep = sel.value;
  sel.replaceChildren(
    ...Array.from({ length: robot.modules }, (_, m) => {
      const o = document.createElement("option");
      o.value = o.textContent = String(m);
      return o;
    }),
  );
  sel.value = Number(keep) < robot.modules ? keep : "0";
  hingePlot.clear();
}

function learnOptions(): LearnOptions {
  const num = (id: string) => Number($<HTMLInputElement>(id).value);
  const primitives = [...document.querySelectorAll<HTMLInputElement>('input[name="prim"]:checked')].map((b) => b.value);
  return {
    primitives,
    optimizer: $<HTMLSelectElement>("optimizer").value as "pso" | "cmaes",
    particles: num("particles"),
    iterations: num("iterations"),
    seed: num("seed"),
    seconds: num("seconds"),
    failures: failureText(),
    warmStart: $<HTMLInputElement>("warm").checked ? robot?.gait ?? "" : "",
  };
}

$("learn-run").addEventListener("click", async () => {
  if (!robot || learning) return;
  const options = learnOptions();
  if (options.primitives.length === 0) return showError("choose at least one primitive to learn");
  learning = new AbortController();
  ($("learn-run") as HTMLButtonElement).disabled = true;
  ($("learn-cancel") as HTMLButtonElement).disabled = false;
  convergence.reset(options.primitives);
  const started = performance.now();
  const status = $("learn-status");
  status.textContent = "starting…";
  const bar = $<HTMLProgressElement>("learn-progress");
  bar.value = 0;
  try {
    const text = await learnInPool(robot.text, robot.name, options, pool, (p) => {
      convergence.push(p.primitive, p.best, p.mean);
      const secs = (performance.now() - started) / 1000;
      const rate = p.evaluations / Math.max(secs, 1e-3);
      const left = p.done > 0 ? (secs / p.done) * (p.total - p.done) : 0;
      bar.value = p.done / p.total;
      status.textContent = `${p.primitive} ${p.iteration}/${p.iterations} · best ${p.best.toFixed(3)} units · ${rate.toFixed(1)} evaluations/s · ${left.toFixed(0)} s left`;
    }, learning.signal);
    lastLearned = text;
    const secs = (performance.now() - started) / 1000;
    status.textContent = `done in ${secs.toFixed(1)} s${pool.restarts ? ` (${pool.restarts} worker restart${pool.restarts > 1 ? "s" : ""})` : ""}`;
    gait = { text, source: "learned here (kept in this browser)" };
    try {
      await idbSet(gaitKey(), text);
    } catch {
      // No IndexedDB: the gait still drives the robot until the page closes.
    }
    load(); // the robot walks with the new gait
  } catch (e) {
    status.textContent = e instanceof DOMException && e.name === "AbortError" ? "cancelled" : "";
    if (!(e instanceof DOMException && e.name === "AbortError")) showError(e instanceof Error ? e.message : String(e));
  } finally {
    learning = null;
    ($("learn-run") as HTMLButtonElement).disabled = false;
    ($("learn-cancel") as HTMLButtonElement).disabled = true;
  }
});
$("learn-cancel").addEventListener("click", () => learning?.abort());

// Gait files: download what drives the robot, upload one (the same JSON `cosmo learn` writes).
$("gait-download").addEventListener("click", () => {
  if (robot?.gait) download(`${robot.name.replace(/^.*\//, "").replace(/\.robot$/, "")}-gaits.json`, robot.gait);
});
$<HTMLInputElement>("gait-upload").addEventListener("change", async (e) => {
  const f = (e.target as HTMLInputElement).files?.[0];
  if (!f) return;
  gaitBefore = gait;
  gait = { text: await f.text(), source: `uploaded ${f.name}` };
  load(); // a gait that does not fit the robot comes back as an error and the old one stays
});
$("gait-shipped").addEventListener("click", async () => {
  gait = null;
  try {
    await idbDel(gaitKey());
  } catch {
    // nothing kept
  }
  load();
});
function download(name: string, text: string, type = "application/json") {
  saveBlob(new Blob([text], { type }), name);
}

// Planning: the RRT here, every expansion's primitives in the pool; the tree grows in 3D and in
// the top view; a goal (click) lights the path to its nearest vertex and the robot replays it.
const topView = new TopView($("topview"), (p) => {
  if (planner && !planning) setGoal(p);
});
let planner: Planner | null = null;
let planning: AbortController | null = null;
let planPrims: string[] = [];
let planSettings: PlanOptions | null = null;
let planGoal: { goal: [number, number]; vertex: number; vertices: number[]; primitives: string[]; distance: number } | null = null;
let lastPlan: { done: number; total: number; vertices: number; coverage: number; seconds: number } | null = null;
let planDrawn = 0;
$<HTMLInputElement>("plan-seed").value = String(state.seed);

function planOptions(): PlanOptions {
  const num = (id: string) => Number($<HTMLInputElement>(id).value);
  return { iterations: num("plan-iterations"), expansions: num("plan-expansions"), seconds: num("plan-seconds"), seed: num("plan-seed"), failures: failureText() };
}

function hexColour(c: string): [number, number, number] {
  const n = parseInt(c.slice(1), 16);
  return [((n >> 16) & 255) / 255, ((n >> 8) & 255) / 255, (n & 255) / 255];
}

/** Redraw the tree (3D and top view) and the path. */
function drawPlan() {
  if (!planner) return;
  const v = planner.vertices(0);
  const n = v.length / 5;
  const edges = new Float64Array(4 * Math.max(0, n - 1));
  const colours = new Float32Array(3 * Math.max(0, n - 1));
  for (let i = 1; i < n; i++) {
    const p = v[5 * i + 2];
    edges.set([v[5 * p], v[5 * p + 1], v[5 * i], v[5 * i + 1]], 4 * (i - 1));
    colours.set(hexColour(PRIMITIVE_COLOURS[planPrims[v[5 * i + 3]]] ?? "#333333"), 3 * (i - 1));
  }
  view.setTree(edges, colours);
  if (planGoal) {
    const path = planGoal.vertices;
    const pe = new Float64Array(4 * Math.max(0, path.length - 1));
    for (let k = 1; k < path.length; k++) pe.set([v[5 * path[k - 1]], v[5 * path[k - 1] + 1], v[5 * path[k]], v[5 * path[k] + 1]], 4 * (k - 1));
    view.setPath(pe);
    view.setGoal(planGoal.goal);
  } else {
    view.setPath(null);
    view.setGoal(null);
  }
  topView.draw({ area: [...planner.area()], vertices: v, primitives: planPrims, path: planGoal?.vertices ?? null, goal: planGoal?.goal ?? null });
  planDrawn = performance.now();
}

function clearPlan() {
  planning?.abort();
  planner?.free();
  planner = null;
  planGoal = null;
  lastPlan = null;
  stopReplay();
  view.setTree(new Float64Array(0), new Float32Array(0));
  view.setPath(null);
  view.setGoal(null);
  $("plan-status").textContent = "";
  $("plan-path").textContent = "";
  $<HTMLProgressElement>("plan-progress").value = 0;
  for (const id of ["plan-svg", "plan-png", "plan-json"]) ($(id) as HTMLButtonElement).disabled = true;
  const ctx = topView.canvas.getContext("2d");
  ctx?.clearRect(0, 0, topView.canvas.width, topView.canvas.height);
  topView.data = null;
}

$("plan-run").addEventListener("click", async () => {
  if (!robot || planning || learning) return;
  if (!robot.gait) return showError("this robot has no gaits to plan with: learn them first (Learn gaits)");
  const options = planOptions();
  clearPlan();
  planning = new AbortController();
  planSettings = options;
  ($("plan-run") as HTMLButtonElement).disabled = true;
  ($("plan-cancel") as HTMLButtonElement).disabled = false;
  const status = $("plan-status");
  const bar = $<HTMLProgressElement>("plan-progress");
  status.textContent = "starting…";
  const started = performance.now();
  const restartsBefore = pool.restarts;
  try {
    const result = await planInPool(robot.text, robot.name, robot.gait, options, pool, (pl, p) => {
      if (!planner) {
        planner = pl;
        planPrims = pl.primitives();
      }
      const secs = (performance.now() - started) / 1000;
      lastPlan = { ...p, seconds: secs };
      bar.value = p.done / p.total;
      const left = p.done > 0 ? (secs / p.done) * (p.total - p.done) : 0;
      status.textContent = `iteration ${p.done}/${p.total} · ${p.vertices} vertices · coverage ${p.coverage.toFixed(2)} % · ${(p.propagations / Math.max(secs, 1e-3)).toFixed(1)} primitives/s · ${left.toFixed(0)} s left`;
      if (performance.now() - planDrawn > 250) drawPlan();
    }, planning.signal);
    planner = result;
    planPrims = result.primitives();
    const secs = (performance.now() - started) / 1000;
    const [done, total] = result.iterations();
    lastPlan = { done, total, vertices: result.vertexCount(), coverage: result.coverage(), seconds: secs };
    const restarts = pool.restarts - restartsBefore;
    status.textContent = `${done < total ? "cancelled at" : "done:"} ${done}/${total} iterations in ${secs.toFixed(1)} s · ${result.vertexCount()} vertices · coverage ${result.coverage().toFixed(2)} %${restarts ? ` (${restarts} worker restart${restarts > 1 ? "s" : ""})` : ""}`;
    bar.value = done / total;
    drawPlan();
    for (const id of ["plan-svg", "plan-png", "plan-json"]) ($(id) as HTMLButtonElement).disabled = false;
  } catch (e) {
    status.textContent = "";
    showError(e instanceof Error ? e.message : String(e));
  } finally {
    planning = null;
    ($("plan-run") as HTMLButtonElement).disabled = false;
    ($("plan-cancel") as HTMLButtonElement).disabled = true;
  }
});
$("plan-cancel").addEventListener("click", () => planning?.abort());

let replayId = 0;
function setGoal(p: [number, number]) {
  if (!planner || !robot) return;
  const path = planner.path(p[0], p[1]) as { goal: [number, number]; vertex: number; vertices: number[]; primitives: string[]; distance: number; end: [number, number] };
  planGoal = path;
  drawPlan();
  $("plan-path").textContent = path.primitives.length
    ? `path: ${path.primitives.length} primitives (${path.primitives.join(", ")}) to vertex ${path.vertex}, ${path.distance.toFixed(2)} units from the goal · replaying…`
    : `the root is the vertex nearest the goal (${path.distance.toFixed(2)} units away): nothing to replay`;
  stopReplay();
  if (!path.primitives.length || !planSettings) return;
  send({
    v: PROTOCOL_VERSION,
    type: "replay",
    id: ++replayId,
    robotText: robot.text,
    file: robot.name,
    gait: robot.gait,
    options: { seconds: planSettings.seconds, failures: planSettings.failures },
    primitives: path.primitives,
    frameSeconds: 1 / 30,
  });
}

/** The replay shown: its frames, where it is (frame index, fractional) and whether it plays. */
let replay: { data: ReplayData; at: number; playing: boolean; last: number; matches: boolean } | null = null;
const slider = $<HTMLInputElement>("replay-time");
function startReplay(data: ReplayData) {
  if (!planGoal || !planner) return;
  const matches = data.end.pose_hash === planner.vertexHash(planGoal.vertex);
  replay = { data, at: 0, playing: true, last: performance.now(), matches };
  send({ v: PROTOCOL_VERSION, type: "pause", paused: true });
  slider.max = String(data.times.length - 1);
  slider.value = "0";
  $("replay-bar").hidden = false;
  $("replay-play").textContent = "pause";
  $("plan-path").textContent = $("plan-path").textContent!.replace(" · replaying…", "") +
    (matches ? " · the replay ends on the vertex's state, bit for bit" : ` · the replay ends elsewhere (hash ${data.end.pose_hash})`);
  showReplayFrame();
}
function stopReplay() {
  if (!replay) return;
  replay = null;
  $("replay-bar").hidden = true;
  send({ v: PROTOCOL_VERSION, type: "pause", paused });
}
function showReplayFrame() {
  if (!replay) return;
  const d = replay.data;
  const i = Math.min(d.times.length - 1, Math.floor(replay.at));
  view.setPoses(d.poses.subarray(i * d.poseFloats, (i + 1) * d.poseFloats));
  slider.value = String(i);
  let prim = 0;
  while (prim + 1 < d.primitiveStarts.length && d.primitiveStarts[prim + 1] <= i) prim++;
  $("replay-label").textContent = `${d.times[i].toFixed(1)} / ${d.times[d.times.length - 1].toFixed(1)} s · ${prim + 1}/${d.end.primitives.length} ${d.end.primitives[prim]}`;
}
function stepReplay(now: number) {
  if (!replay || !replay.playing) return;
  const d = replay.data;
  const dt = (now - replay.last) / 1000;
  replay.last = now;
  const speed = Number($<HTMLSelectElement>("replay-speed").value) || 1;
  const frameSeconds = d.times.length > 1 ? d.times[1] - d.times[0] : 1;
  replay.at = Math.min(d.times.length - 1, replay.at + (dt * speed) / frameSeconds);
  if (replay.at >= d.times.length - 1) {
    replay.playing = false;
    $("replay-play").textContent = "play";
  }
  showReplayFrame();
}
$("replay-play").addEventListener("click", () => {
  if (!replay) return;
  if (!replay.playing && replay.at >= replay.data.times.length - 1) replay.at = 0;
  replay.playing = !replay.playing;
  replay.last = performance.now();
  $("replay-play").textContent = replay.playing ? "pause" : "play";
});
slider.addEventListener("input", () => {
  if (!replay) return;
  replay.playing = false;
  $("replay-play").textContent = "play";
  replay.at = Number(slider.value);
  showReplayFrame();
});
$("replay-live").addEventListener("click", stopReplay);
$("plan-svg").addEventListener("click", () => download(`${robot?.name ?? "plan"}-plan.svg`, topView.svg(), "image/svg+xml"));
$("plan-png").addEventListener("click", async () => {
  const b = await topView.png();
  if (b) saveBlob(b, `${robot?.name ?? "plan"}-plan.png`);
});
$("plan-json").addEventListener("click", () => {
  if (planner) download(`${robot?.name ?? "plan"}-plan.json`, planner.report(planGoal?.goal[0], planGoal?.goal[1]) + "\n");
});

// Recovery (A5): the core's state machine here, its plans and learning runs in the pool; a
// timeline of the steps against the threshold; detached modules leave the robot in 3D and the
// detached robot takes over.
let recovering: AbortController | null = null;
let recoverReport: string | null = null;
let recSteps: RecoveryStep[] = [];
let recThreshold: number | null = null;
let recHealthy: number[] = [];
let recSvg: SVGSVGElement | null = null;
/** The modules the last detaching sent out of the robot (tests read it). */
let lastLeaving: number[] = [];

function drawTimeline(running: string | null) {
  recSvg = timeline({ steps: recSteps, threshold: recThreshold, healthy: recHealthy, running });
  $("rec-timeline").replaceChildren(recSvg);
}

function recoverOptions(): RecoverOptions {
  const num = (id: string) => Number($<HTMLInputElement>(id).value);
  const t = $<HTMLInputElement>("rec-threshold").value.trim();
  return {
    failures: failureText(),
    seed: num("rec-seed"),
    planIterations: num("rec-iterations"),
    expansions: num("rec-expansions"),
    seconds: num("rec-seconds"),
    learnIterations: num("rec-learn"),
    particles: num("rec-particles"),
    rounds: num("rec-rounds"),
    ...(t === "" ? {} : { threshold: Number(t) }),
  };
}

$("rec-run").addEventListener("click", async () => {
  if (!robot || recovering || planning || learning) return;
  if (!robot.gait) return showError("this robot has no gaits to recover with: learn them first (Learn gaits)");
  const options = recoverOptions();
  if (!options.failures) return showError("break at least one module first: click modules to cycle healthy → fix-joint → free-joint");
  recovering = new AbortController();
  recoverReport = null;
  recSteps = [];
  recHealthy = [];
  recThreshold = options.threshold ?? null;
  ($("rec-run") as HTMLButtonElement).disabled = true;
  ($("rec-cancel") as HTMLButtonElement).disabled = false;
  for (const id of ["rec-svg", "rec-png", "rec-json"]) ($(id) as HTMLButtonElement).disabled = true;
  $("rec-outcome").textContent = "";
  const status = $("rec-status");
  const started = performance.now();
  const original = { text: robot.text, name: robot.name, gait: robot.gait };
  let detachedShown = false;
  let phase = "";
  drawTimeline("starting");
  try {
    recoverReport = await recoverInPool(original.text, original.name, original.gait, options, pool, {
      onRequest: (r) => {
        phase = r.type === "learn" ? `re-learning (round ${r.round}${r.detached ? ", detached" : ""})` : r.phase === "healthy" ? "healthy plan" : "planning";
        drawTimeline(r.type === "learn" ? "learning" : r.phase === "healthy" ? "healthy" : "planning");
        status.textContent = `${phase}…`;
        // The detached robot takes over in 3D when its first plan starts.
        if (r.type === "plan" && !detachedShown && recSteps.some((s) => s.step === "detach")) {
          detachedShown = true;
          window.setTimeout(() => {
            send({ v: PROTOCOL_VERSION, type: "load", robot: { kind: "text", text: r.robot, file: "detached.robot" }, gait: r.gaits, primitive: state.primitive, failures: r.options.failures, failAtS: 0 });
          }, 1600);
        }
      },
      onResult: (r, result, steps) => {
        const before = recSteps.some((s) => s.step === "detach");
        recSteps = steps;
        if (r.type === "plan" && r.phase === "healthy") {
          recHealthy.push(result as number);
        }
        const detach = steps.find((s) => s.step === "detach");
        if (detach && !before && detach.step === "detach") {
          // Modules that leave their place: broken ones detached or substituted, and healthy ones
          // moving into a substituted one's cell (they reappear there in the detached robot).
          // Broken modules kept (removing them would split the robot) stay.
          const leaving = (detach.fates as { fate: string }[]).flatMap((f, m) => (["detached", "substituted", "moved"].includes(f.fate) ? [m] : []));
          view.leave(leaving);
          lastLeaving = leaving;
        }
      },
      onPlanProgress: (p) => (status.textContent = `${phase}: iteration ${p.done}/${p.total} · coverage ${p.coverage.toFixed(2)} % · ${((performance.now() - started) / 1000).toFixed(0)} s`),
      onLearnProgress: (p) => (status.textContent = `${phase}: ${p.primitive} ${p.iteration}/${p.iterations} · ${p.done}/${p.total} iterations · ${((performance.now() - started) / 1000).toFixed(0)} s`),
    }, recovering.signal);
    const rep = JSON.parse(recoverReport) as { outcome: string; threshold_percent: number; healthy_coverage_percent: number[]; best_before_detaching_percent: number; best_after_detaching_percent: number | null };
    recThreshold = rep.threshold_percent;
    recHealthy = rep.healthy_coverage_percent;
    drawTimeline(null);
    const words: Record<string, string> = {
      healthy_enough: "healthy enough: the broken robot already reaches the threshold",
      recovered_by_relearning: "recovered by re-learning its gaits",
      recovered_by_detaching: "recovered by detaching the broken modules",
      not_recovered: "not recovered",
    };
    $("rec-outcome").textContent = `Outcome: ${words[rep.outcome] ?? rep.outcome} · best ${rep.best_before_detaching_percent.toFixed(2)} % keeping the broken modules${rep.best_after_detaching_percent !== null ? `, ${rep.best_after_detaching_percent.toFixed(2)} % after detaching` : ""} · threshold ${rep.threshold_percent.toFixed(2)} %`;
    status.textContent = `done in ${((performance.now() - started) / 1000).toFixed(1)} s`;
    for (const id of ["rec-svg", "rec-png", "rec-json"]) ($(id) as HTMLButtonElement).disabled = false;
  } catch (e) {
    const aborted = recovering?.signal.aborted === true;
    status.textContent = aborted ? "cancelled" : "";
    drawTimeline(null);
    if (!aborted) showError(e instanceof Error ? e.message : String(e));
  } finally {
    recovering = null;
    ($("rec-run") as HTMLButtonElement).disabled = false;
    ($("rec-cancel") as HTMLButtonElement).disabled = true;
  }
});
$("rec-cancel").addEventListener("click", () => {
  recovering?.abort();
  pool.cancel();
});
$("rec-svg").addEventListener("click", () => recSvg && downloadSvg(recSvg, "recovery.svg"));
$("rec-png").addEventListener("click", () => recSvg && void downloadPng(recSvg, "recovery.png"));
$("rec-json").addEventListener("click", () => recoverReport && download("recovery.json", recoverReport + "\n"));

// The render loop: draw the latest poses; a status line with time, position and frame rate.
/** `?quality=full` keeps full quality however slow the frames (screenshots, comparisons). */
const fixedQuality = params.get("quality") === "full";
let lastPlotDraw = 0;
let fpsFrames = 0;
let fpsStart = performance.now();
let fps = 0;
function frame() {
  stepReplay(performance.now());
  view.render();
  fpsFrames++;
  const now = performance.now();
  if (now - fpsStart >= 1000) {
    fps = (fpsFrames * 1000) / (now - fpsStart);
    fpsFrames = 0;
    fpsStart = now;
    if (!fixedQuality) view.adapt(fps);
  }
  // The hinge plot redraws ten times a second: enough to read, cheap for the frame.
  if (now - lastPlotDraw > 100) {
    lastPlotDraw = now;
    hingePlot.draw();
  }
  if (lastFrame) {
    const [x, y] = lastFrame.position;
    $("status").textContent =
      `t ${lastFrame.time.toFixed(1)} s · (${x.toFixed(2)}, ${y.toFixed(2)}) units · ${state.primitive} ${lastFrame.progress.toFixed(2)} · ${fps.toFixed(0)} fps`;
  }
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);

// For tests and the curious: the latest frame, read-only.
(window as unknown as { cosmo: unknown }).cosmo = {
  frame: () => lastFrame && { time: lastFrame.time, position: [...lastFrame.position], progress: lastFrame.progress },
  robot: () => robot && { name: robot.name, modules: robot.modules, hingeStates: [...robot.hingeStates] },
  fps: () => fps,
  quality: () => view.quality,
  firstFrameAt: () => firstFrameAt,
  screenPoint: (m: number) => view.screenPoint(m),
  learned: () => lastLearned,
  plottedIterations: () => convergence.points(),
  poolRestarts: () => pool.restarts,
  /** Kill the worker that gets the n-th task from now, mid-task (a crash, for tests). */
  crashWorkerAtTask: (n: number) => (pool.crashAtDispatch = pool.dispatched + n),
  colour: (m: number) => view.colour(m),
  plan: () => lastPlan && { ...lastPlan, running: planning !== null },
  planReport: () => planner?.report(planGoal?.goal[0], planGoal?.goal[1]) ?? null,
  topViewPoint: (x: number, y: number) => topView.toClient(x, y),
  groundPoint: (x: number, y: number) => view.groundScreenPoint(x, y),
  planPath: () => planGoal && { vertex: planGoal.vertex, primitives: [...planGoal.primitives], vertices: [...planGoal.vertices] },
  replay: () => replay && { frames: replay.data.times.length, at: replay.at, playing: replay.playing, matches: replay.matches, end: replay.data.end },
  seekReplay: (i: number) => {
    if (!replay) return;
    replay.playing = false;
    replay.at = i;
    showReplayFrame();
  },
  drawnCentre: () => view.centreUnits(),
  leaving: () => [...lastLeaving],
  recovery: () => ({ running: recovering !== null, steps: recSteps, threshold: recThreshold, healthy: [...recHealthy], report: recoverReport }),
};
