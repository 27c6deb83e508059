// The Learn gaits panel: the optimiser here, its evaluations in the pool of workers; the
// result drives the robot and is kept in this browser. Gait files download and upload (the
// same JSON `cosmo learn` writes).
import { $, type App } from "../app";
import { learnInPool, type LearnOptions } from "../learn";
import { ConvergencePlot } from "../plots";

export function learnPanel(app: App) {
  const { pool } = app;
  $("pool-size").textContent = `${pool.size} workers`;
  const convergence = new ConvergencePlot($("convergence"));
  let lastLearned: string | null = null;
  $("conv-svg").addEventListener("click", () => convergence.download("svg"));
  $("conv-png").addEventListener("click", () => convergence.download("png"));

  app.listen((m) => {
    if (m.type !== "loaded") return;
    const robot = m.robot;
    for (const box of document.querySelectorAll<HTMLInputElement>('input[name="prim"]')) {
      box.disabled = !robot.primitives.includes(box.value);
      if (box.disabled) box.checked = false;
    }
    $("gait-source").textContent = app.gait ? app.gait.source : robot.shippedGaits ? "shipped gaits" : "default wave";
    $<HTMLButtonElement>("gait-download").disabled = robot.gait === "";
  });

  const options = (): LearnOptions => {
    const num = (id: string) => Number($<HTMLInputElement>(id).value);
    const primitives = [...document.querySelectorAll<HTMLInputElement>('input[name="prim"]:checked')].map((b) => b.value);
    return {
      primitives,
      optimizer: $<HTMLSelectElement>("optimizer").value as "pso" | "cmaes",
      particles: num("particles"),
      iterations: num("iterations"),
      seed: num("seed"),
      seconds: num("seconds"),
      failures: app.failureText(),
      warmStart: $<HTMLInputElement>("warm").checked ? app.robot?.gait ?? "" : "",
    };
  };

  $("learn-run").addEventListener("click", async () => {
    const robot = app.robot;
    if (!robot || app.learning) return;
    if (!app.fieldsValid("learn")) return;
    const o = options();
    if (o.primitives.length === 0) return app.showError("choose at least one primitive to learn");
    const run = (app.learning = new AbortController());
    $<HTMLButtonElement>("learn-run").disabled = true;
    $<HTMLButtonElement>("learn-cancel").disabled = false;
    convergence.reset(o.primitives);
    const started = performance.now();
    const status = $("learn-status");
    status.textContent = "starting…";
    const bar = $<HTMLProgressElement>("learn-progress");
    bar.value = 0;
    try {
      const text = await learnInPool(robot.text, robot.name, o, pool, (p) => {
        convergence.push(p.primitive, p.best, p.mean);
        const secs = (performance.now() - started) / 1000;
        const rate = p.evaluations / Math.max(secs, 1e-3);
        const left = p.done > 0 ? (secs / p.done) * (p.total - p.done) : 0;
        bar.value = p.done / p.total;
        status.textContent = `${p.primitive} ${p.iteration}/${p.iterations} · best ${p.best.toFixed(3)} units · ${rate.toFixed(1)} evaluations/s · ${left.toFixed(0)} s left`;
      }, run.signal);
      lastLearned = text;
      const secs = (performance.now() - started) / 1000;
      status.textContent = `done in ${secs.toFixed(1)} s${pool.restarts ? ` (${pool.restarts} worker restart${pool.restarts > 1 ? "s" : ""})` : ""}`;
      await app.keepGait(text); // the robot walks with the new gait
    } catch (e) {
      const aborted = e instanceof DOMException && e.name === "AbortError";
      status.textContent = aborted ? "cancelled" : "";
      if (!aborted) app.showError(e instanceof Error ? e.message : String(e));
    } finally {
      app.learning = null;
      $<HTMLButtonElement>("learn-run").disabled = false;
      $<HTMLButtonElement>("learn-cancel").disabled = true;
    }
  });
  $("learn-cancel").addEventListener("click", () => app.learning?.abort());

  $("gait-download").addEventListener("click", () => {
    const r = app.robot;
    if (r?.gait) app.download(`${r.name.replace(/^.*\//, "").replace(/\.robot$/, "")}-gaits.json`, r.gait);
  });
  $<HTMLInputElement>("gait-upload").addEventListener("change", async (e) => {
    const f = (e.target as HTMLInputElement).files?.[0];
    if (!f) return;
    app.gaitBefore = app.gait;
    app.gait = { text: await f.text(), source: `uploaded ${f.name}` };
    app.load(); // a gait that does not fit the robot comes back as an error and the old one stays
  });
  $("gait-shipped").addEventListener("click", () => void app.forgetGait());

  return { learned: () => lastLearned, plottedIterations: () => convergence.points() };
}
