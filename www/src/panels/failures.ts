// The Failures panel: click a module in the view to cycle it healthy → fix-joint → free-joint
// (the running robot changes now and goes on, nothing restarts); when the failures of a link
// happen; the seed; the size of the failure space (E2.2).
import { $, onViewClick, type App } from "../app";
import { PROTOCOL_VERSION } from "../protocol";
import { STATE_WORDS } from "../view";

export function failuresPanel(app: App) {
  const { state } = app;
  const list = $("module-list");
  /** The keyboard's way to the modules: one button per module, its number, name and state in
   * words; focusing one selects the module in the view, pressing it cycles it as a click does. */
  const drawList = () => {
    const robot = app.robot;
    if (!robot) return;
    if (list.childElementCount !== robot.modules) {
      const buttons = Array.from({ length: robot.modules }, (_, m) => {
        const b = document.createElement("button");
        b.dataset.module = String(m);
        b.addEventListener("click", () => cycle(m));
        b.addEventListener("focus", () => app.view.select(m));
        b.addEventListener("blur", () => app.view.select(null));
        return b;
      });
      list.replaceChildren(...buttons);
    }
    list.querySelectorAll<HTMLButtonElement>("button").forEach((b, m) => {
      const s = robot.hingeStates[m] ?? "healthy";
      b.textContent = `${m} ${robot.labels[m] ?? ""}: ${STATE_WORDS[s] ?? s}`;
      b.className = `module-state ${s}`;
      b.disabled = s === "locked";
    });
  };
  /** Every change of a module's state so far, the last last: what "undo last" goes back on. A
   * new robot, or heal all, starts over. */
  const history: { module: number; was: "fix" | "free" | undefined }[] = [];
  const undo = $<HTMLButtonElement>("undo-failure");
  const setState = (m: number, next: "fix" | "free" | "healthy") => {
    if (next === "healthy") state.failures.delete(m);
    else state.failures.set(m, next);
    app.send({ v: PROTOCOL_VERSION, type: "failure", module: m, kind: next });
    app.syncUrl();
    update();
  };
  /** A plan is of the robot as it was when it started: a change asked for meanwhile is said to
   * wait, not silently ignored. */
  const heldByPlan = (m: number, then: string) => {
    if (app.planning) app.showError(`module ${m} stays as it is while the plan runs (it plans the robot as it started): ${then} once the plan is done or cancelled`);
    return app.planning !== null;
  };
  undo.addEventListener("click", () => {
    const last = history.at(-1);
    if (!last || heldByPlan(last.module, "undo")) return; // kept for the undo after the plan
    history.pop();
    undo.disabled = history.length === 0;
    setState(last.module, last.was ?? "healthy");
  });
  app.listen((m) => {
    if (m.type === "loaded") {
      history.length = 0;
      undo.disabled = true;
    }
  });
  const cycle = (m: number) => {
    if (heldByPlan(m, "break or mend it")) return;
    const now = state.failures.get(m);
    const next = now === undefined ? "fix" : now === "fix" ? "free" : "healthy";
    history.push({ module: m, was: now });
    undo.disabled = false;
    setState(m, next);
  };
  const update = () => {
    if (!app.robot) return;
    $("failures").textContent = state.failures.size
      ? [...state.failures.entries()].map(([m, k]) => `module ${m}: ${k === "fix" ? "fix-joint" : "free-joint"}`).join("; ")
      : "none";
    app.send({ v: PROTOCOL_VERSION, type: "space", modules: app.robot.modules, maxBroken: 3 });
  };
  app.listen((m) => {
    if (m.type === "loaded") {
      list.replaceChildren();
      update();
      drawList();
    } else if (m.type === "frame" && m.states) drawList();
    else if (m.type === "space")
      $("space-text").textContent =
        `Failure space, up to ${m.maxBroken} broken of ${m.modules} modules: ` +
        `${BigInt(m.oneKind).toLocaleString("en")} states with one kind, ` +
        `${BigInt(m.twoKinds).toLocaleString("en")} with fix and free.`;
  });
  onViewClick(app, (m) => {
    // The ground is the plan's; while a route walks (Go to), a module clicked breaks its robot.
    if (m !== null && !app.routing) cycle(m);
  });
  const labels = $<HTMLInputElement>("show-labels");
  labels.addEventListener("change", () => app.view.setLabels(labels.checked));
  $("heal").addEventListener("click", () => {
    for (const m of state.failures.keys()) app.send({ v: PROTOCOL_VERSION, type: "failure", module: m, kind: "healthy" });
    state.failures.clear();
    history.length = 0;
    undo.disabled = true;
    app.syncUrl();
    update();
  });
  const failAt = $<HTMLInputElement>("fail-at");
  const seed = $<HTMLInputElement>("seed");
  failAt.value = String(state.failAtS);
  seed.value = String(state.seed);
  seed.addEventListener("change", () => {
    const v = Number(seed.value);
    state.seed = Number.isSafeInteger(v) && v >= 0 ? v : 0;
    app.syncUrl();
  });
  failAt.addEventListener("change", () => {
    const v = Number(failAt.value);
    state.failAtS = Number.isFinite(v) && v >= 0 ? v : 0;
    app.syncUrl();
    app.load();
  });
}
