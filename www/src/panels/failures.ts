// The Failures panel: click a module in the view to cycle it healthy → fix-joint → free-joint;
// when the failures happen; the seed; the size of the failure space (E2.2).
import { $, onViewClick, type App } from "../app";
import { PROTOCOL_VERSION } from "../protocol";

export function failuresPanel(app: App) {
  const { state } = app;
  const update = () => {
    if (!app.robot) return;
    $("failures").textContent = state.failures.size
      ? [...state.failures.entries()].map(([m, k]) => `module ${m}: ${k === "fix" ? "fix-joint" : "free-joint"}`).join("; ")
      : "none";
    app.send({ v: PROTOCOL_VERSION, type: "space", modules: app.robot.modules, maxBroken: 3 });
  };
  app.listen((m) => {
    if (m.type === "loaded") update();
    else if (m.type === "space")
      $("space").textContent =
        `Failure space (E2.2), up to ${m.maxBroken} broken of ${m.modules} modules: ` +
        `${BigInt(m.oneKind).toLocaleString("en")} states with one kind, ` +
        `${BigInt(m.twoKinds).toLocaleString("en")} with fix and free.`;
  });
  onViewClick(app, (m) => {
    if (m === null || app.planning) return; // the ground is the plan's; a plan is of the robot as it is
    const now = state.failures.get(m);
    if (now === undefined) state.failures.set(m, "fix");
    else if (now === "fix") state.failures.set(m, "free");
    else state.failures.delete(m);
    app.syncUrl();
    app.load();
  });
  $("heal").addEventListener("click", () => {
    state.failures.clear();
    app.syncUrl();
    app.load();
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
