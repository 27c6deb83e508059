// The page: renders what the simulation worker sends and turns clicks and keys into messages.
// It never simulates: the core runs in the worker (src/sim-worker.ts).
import { View } from "./view";
import { isCurrent, PROTOCOL_VERSION, type FromSim, type Primitive, type RobotInfo, type ToSim } from "./protocol";
import { readState, writeState, type AppState } from "./state";

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const params = new URLSearchParams(location.search);
if (params.get("embed") === "1") document.body.classList.add("embed");

const view = new View($("view"));
const state: AppState = readState(location.search);
let robot: RobotInfo | null = null;
let lastFrame: Extract<FromSim, { type: "frame" }> | null = null;
let paused = false;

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
    gait: "",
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
      load();
      break;
    }
    case "loaded":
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
      setPrimitive(state.primitive);
      break;
    case "frame":
      lastFrame = m;
      view.setPoses(m.poses);
      break;
    case "checked": {
      const box = $<HTMLTextAreaElement>("editor");
      box.classList.toggle("invalid", m.error !== null);
      $("editor-error").textContent = m.error ? `line ${m.error.line}: ${m.error.message}` : "";
      ($("apply") as HTMLButtonElement).disabled = m.error !== null || box.value === robot?.text;
      break;
    }
    case "space":
      $("space").textContent =
        `Failure space (E2.2), up to ${m.maxBroken} broken of ${m.modules} modules: ` +
        `${BigInt(m.oneKind).toLocaleString("en")} states with one kind, ` +
        `${BigInt(m.twoKinds).toLocaleString("en")} with fix and free.`;
      break;
    case "error":
      // A robot that failed to load leaves the one shown running.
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
  load();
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
function checkEditor() {
  const text = $<HTMLTextAreaElement>("editor").value;
  send({ v: PROTOCOL_VERSION, type: "check", text, file: state.robotFile });
}
$("editor").addEventListener("input", () => {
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

// The render loop: draw the latest poses; a status line with time, position and frame rate.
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
  screenPoint: (m: number) => view.screenPoint(m),
  colour: (m: number) => view.colour(m),
};
