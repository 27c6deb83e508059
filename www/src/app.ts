// The page's state and the few actions every panel shares: the robot shown and its gaits, the
// URL, the simulation worker, the pool of evaluation workers and the runs in progress. Panels
// (www/src/panels/) read and change it and listen to the worker through it; none holds state
// another panel needs.
import { View } from "./view";
import { isCurrent, PROTOCOL_VERSION, type FromSim, type Primitive, type RobotInfo, type ToSim } from "./protocol";
import { readState, writeState, type AppState } from "./state";
import { WorkerPool } from "./pool";
import { get as idbGet, set as idbSet, del as idbDel } from "idb-keyval";
import { saveBlob } from "./download";

export const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

/** A gait file driving the robot, and where it came from (shown in the Learn panel). */
export interface Gait {
  text: string;
  source: string;
}

/** A message from the simulation worker, as panels receive it. */
export type Listener = (m: FromSim) => void;

export class App {
  readonly state: AppState = readState(location.search);
  readonly view = new View($("view"));
  readonly pool = new WorkerPool(WorkerPool.defaultSize(), () => new Worker(new URL("./eval-worker.ts", import.meta.url), { type: "module" }));
  /** The robot shown, once the worker built it. */
  robot: RobotInfo | null = null;
  /** A gait file the user learned or uploaded for the robot shown; null: its shipped gaits. */
  gait: Gait | null = null;
  /** The gait before an upload, restored if the upload does not load. */
  gaitBefore: Gait | null | undefined;
  /** The latest simulated frame. */
  lastFrame: Extract<FromSim, { type: "frame" }> | null = null;
  /** Simulated frames received so far: the render loop draws the status and plots on news. */
  framesReceived = 0;
  /** When the first simulated frame arrived (ms since navigation started): the page is live. */
  firstFrameAt: number | null = null;
  paused = false;
  /** A replay is shown: the live robot's poses are not drawn. */
  replaying = false;
  /** The runs in progress (each panel starts its own; some wait for the others). */
  learning: AbortController | null = null;
  planning: AbortController | null = null;
  recovering: AbortController | null = null;
  /** A route of the Go to panel, armed (waiting for its goal) or walking: module clicks break
   * its robot, ground clicks set its goal. */
  routing: AbortController | null = null;
  /** A robot file being loaded: it becomes the state's robot only once the worker built it. */
  private pending: { text: string; file: string } | null = null;
  /** The failures before that load, restored if it fails. */
  private pendingFailures = new Map<number, "fix" | "free">();
  /** Why the link's robot file was not shown, kept over the load that replaces it. */
  private linkError: string | null = null;
  private readonly listeners: Listener[] = [];
  private readonly worker = new Worker(new URL("./sim-worker.ts", import.meta.url), { type: "module" });

  constructor() {
    if (new URLSearchParams(location.search).get("text") && this.state.robotText === null)
      this.linkError = `the robot file in this link is cut short or damaged. Showing the shipped ${this.state.robot} instead.`;
    this.worker.onmessage = (e: MessageEvent<FromSim>) => this.receive(e.data);
    this.worker.onerror = (e) => this.showError(`the simulation worker failed: ${e.message}`);
  }

  send(m: ToSim) {
    this.worker.postMessage(m);
  }

  /** Every message of the simulation worker, after the app has taken what it keeps. */
  listen(f: Listener) {
    this.listeners.push(f);
  }

  showError(text: string | null) {
    const e = $("error");
    e.hidden = text === null;
    e.textContent = text ?? ""; // text, never HTML
  }

  failureText(): string {
    return [...this.state.failures.entries()]
      .sort((a, b) => a[0] - b[0])
      .map(([m, k]) => `${m}:${k}`)
      .join(",");
  }

  syncUrl() {
    history.replaceState(null, "", `${location.pathname}${writeState(this.state)}`);
    for (const f of this.urlListeners) f();
  }

  /** The address of what is shown, as the app or as an embed (share, embed, "open in"). */
  linkTo(embed: boolean): string {
    return `${location.origin}${location.pathname}${writeState(this.state, embed)}`;
  }

  /** Call `f` whenever the URL state changes. */
  onUrl(f: () => void) {
    this.urlListeners.push(f);
  }
  private readonly urlListeners: (() => void)[] = [];

  /** (Re)load the robot: the state's (or the file being loaded), its gait and failures. */
  load() {
    const s = this.state;
    const text = this.pending ?? (s.robotText !== null ? { text: s.robotText, file: s.robotFile } : null);
    this.send({
      v: PROTOCOL_VERSION,
      type: "load",
      robot: text ? { kind: "text", ...text } : { kind: "shipped", name: s.robot },
      gait: this.gait?.text ?? "",
      primitive: s.primitive,
      failures: this.failureText(),
      failAtS: s.failAtS,
    });
  }

  /** Load a robot file's text: it replaces the robot (healthy) once the worker built it. */
  loadRobotText(text: string, file: string) {
    this.pending = { text, file };
    this.pendingFailures = new Map(this.state.failures);
    this.state.failures.clear();
    this.syncUrl();
    this.load();
  }

  setPrimitive(p: Primitive) {
    this.state.primitive = p;
    for (const b of document.querySelectorAll<HTMLButtonElement>("[data-primitive]")) b.classList.toggle("active", b.dataset.primitive === p);
    this.send({ v: PROTOCOL_VERSION, type: "primitive", primitive: p });
    this.syncUrl();
  }

  /** The key gaits are kept under in IndexedDB: the robot and its failures. */
  private gaitKey() {
    return `gait:${this.state.robotText !== null ? this.state.robotFile : this.state.robot}:${this.failureText()}`;
  }

  /** The gait kept in this browser for the robot and failures shown, if any. */
  async restoreGait() {
    this.gait = null;
    try {
      const text = await idbGet<string>(this.gaitKey());
      if (typeof text === "string") this.gait = { text, source: "learned here (kept in this browser)" };
    } catch {
      // No IndexedDB (private mode): gaits just do not persist.
    }
  }

  /** Drive the robot with a gait learned here, and keep it in this browser. */
  async keepGait(text: string) {
    this.gait = { text, source: "learned here (kept in this browser)" };
    try {
      await idbSet(this.gaitKey(), text);
    } catch {
      // No IndexedDB: the gait still drives the robot until the page closes.
    }
    this.load();
  }

  /** Back to the shipped gaits (or the default wave), forgetting the one kept. */
  async forgetGait() {
    this.gait = null;
    try {
      await idbDel(this.gaitKey());
    } catch {
      // nothing kept
    }
    this.load();
  }

  /** Whether every field of a panel holds a value its limits allow; if not, the first one that
   * does not is named (by its label) with the browser's reason, and focused. */
  fieldsValid(panel: string): boolean {
    for (const input of document.querySelectorAll<HTMLInputElement>(`#${panel} input`)) {
      if (input.checkValidity()) continue;
      const label = input.closest("label")?.firstChild?.textContent?.trim() ?? input.id;
      this.showError(`${label}: ${input.validationMessage}`);
      input.focus();
      return false;
    }
    return true;
  }

  /** The shown robot's name as downloads begin with it: `dog` for robots/dog.robot. */
  stem(): string {
    const name = this.robot?.name ?? this.state.robot;
    return name.replace(/^.*\//, "").replace(/\.robot$/, "") || "robot";
  }

  download(name: string, text: string, type = "application/json") {
    saveBlob(new Blob([text], { type }), name);
  }

  private receive(m: FromSim) {
    if (!isCurrent(m)) return this.showError(`worker speaks protocol ${String(m.v)}, page ${PROTOCOL_VERSION}`);
    switch (m.type) {
      case "ready":
        if (!m.robots.includes(this.state.robot)) this.state.robot = "cross";
        break;
      case "loaded":
        this.gaitBefore = undefined;
        if (this.pending) {
          this.state.robotText = this.pending.text;
          this.state.robotFile = this.pending.file;
          this.pending = null;
          this.syncUrl(); // the edited robot is in the link now
        }
        this.robot = m.robot;
        this.showError(this.linkError);
        this.linkError = null;
        this.view.setRobot(m.robot);
        break;
      case "frame":
        this.firstFrameAt ??= performance.now();
        this.lastFrame = m;
        this.framesReceived++;
        if (m.states && this.robot) {
          this.robot.hingeStates = m.states;
          this.view.setStates(m.states);
        }
        if (!this.replaying) this.view.setPoses(m.poses);
        break;
      case "error":
        if (m.replay !== undefined) break; // the plan panel's
        // A robot or gait that failed to load leaves the one shown running.
        if (this.gaitBefore !== undefined) this.gait = this.gaitBefore;
        this.gaitBefore = undefined;
        if (this.pending) this.state.failures = this.pendingFailures;
        this.pending = null;
        this.showError(m.message);
        if (this.robot === null && this.state.robotText !== null) {
          // The robot file a link carried does not load (edited by hand, or a newer format):
          // say so, and show the shipped robot instead of nothing.
          this.linkError = `the robot file in this link (${this.state.robotFile}) does not load: ${m.message}. Showing the shipped ${this.state.robot} instead.`;
          this.state.robotText = null;
          this.state.failures.clear();
          this.syncUrl();
          this.load();
        }
        break;
    }
    for (const f of this.listeners) f(m);
  }
}

/** A click (not a drag, which orbits) on the 3D view: the module under it, else the ground point. */
/** Disable button `from` and enable `to`, the one that now makes sense (start → cancel, and back
 * when the run ends). Focus follows if it was on `from` (disabled, it would drop to the page's
 * body), so a keyboard user goes on from the control they used; focus elsewhere stays. */
export function handOver(from: string, to: string) {
  const a = $<HTMLButtonElement>(from);
  const b = $<HTMLButtonElement>(to);
  const focused = document.activeElement === a;
  b.disabled = false;
  a.disabled = true;
  if (focused) b.focus();
}

export function onViewClick(app: App, f: (module: number | null, ground: [number, number] | null) => void) {
  let down: [number, number] | null = null;
  const el = app.view.renderer.domElement;
  el.addEventListener("pointerdown", (e) => (down = [e.clientX, e.clientY]));
  el.addEventListener("pointerup", (e) => {
    if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;
    const m = app.view.pick(e.clientX, e.clientY);
    f(m, m === null ? app.view.groundPoint(e.clientX, e.clientY) : null);
  });
}
