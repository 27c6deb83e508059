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
      view.setPoses(m.poses);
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
    case "error":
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
  if (m === null) return;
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
function download(name: string, text: string) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([text], { type: "application/json" }));
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// The render loop: draw the latest poses; a status line with time, position and frame rate.
/** `?quality=full` keeps full quality however slow the frames (screenshots, comparisons). */
const fixedQuality = params.get("quality") === "full";
let lastPlotDraw = 0;
let fpsFrames = 0;
let fpsStart = performance.now();
let fps = 0;
function frame() {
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
};
