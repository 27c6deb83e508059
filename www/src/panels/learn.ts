// The Learn gaits panel: the optimiser here, its evaluations in the pool of workers. A result
// is offered beside the gaits driving the robot, never swapped in unasked: used, it drives the
// robot and is kept in this browser; discarded, nothing changes. Gait files download and upload
// (the same JSON `cosmo learn` writes).
import { $, handOver, type App } from "../app";
import { estimate, recordRate } from "../cost";
import { learnInPool, type LearnOptions } from "../learn";
import { ConvergencePlot } from "../plots";

export function learnPanel(app: App) {
  const { pool } = app;
  $("pool-size").textContent = `${pool.size} workers`;
  const convergence = new ConvergencePlot($("convergence"));
  let lastLearned: string | null = null;
  /** A learned gait file offered, not yet used or discarded. */
  let pendingText: string | null = null;
  $("conv-svg").addEventListener("click", () => convergence.download("svg", app.stem()));
  $("conv-png").addEventListener("click", () => convergence.download("png", app.stem()));

  app.listen((m) => {
    if (m.type !== "loaded") return;
    // A gait learned for the robot as it was is not offered for another one.
    $("learn-offer").hidden = true;
    pendingText = null;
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

  /** Module-seconds a learning run of `o` simulates: every particle, iteration and primitive a trial. */
  const work = (o: LearnOptions) => o.particles * o.iterations * o.primitives.length * o.seconds * (app.robot?.modules ?? 0);
  const showEstimate = () => {
    const o = options();
    $("learn-estimate").textContent = app.robot && o.primitives.length ? `Cost: ${o.particles * o.iterations * o.primitives.length} trials of ${o.seconds} s, ${estimate(work(o), pool.size).text}.` : "";
  };
  for (const id of ["particles", "iterations", "seconds"]) $(id).addEventListener("input", showEstimate);
  for (const b of document.querySelectorAll<HTMLInputElement>('input[name="prim"]')) b.addEventListener("change", showEstimate);
  app.listen((m) => m.type === "loaded" && showEstimate());

  $("learn-run").addEventListener("click", async () => {
    const robot = app.robot;
    if (!robot || app.learning || app.routing) return;
    if (!app.fieldsValid("learn")) return;
    const o = options();
    if (o.primitives.length === 0) return app.showError("choose at least one primitive to learn");
    const run = (app.learning = new AbortController());
    handOver("learn-run", "learn-cancel");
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
      recordRate(work(o), secs);
      showEstimate();
      status.textContent = `done in ${secs.toFixed(1)} s${pool.restarts ? ` (${pool.restarts} worker restart${pool.restarts > 1 ? "s" : ""})` : ""}`;
      offer(text, o, robot.gait, $("gait-source").textContent ?? "the gaits driving it");
    } catch (e) {
      const aborted = e instanceof DOMException && e.name === "AbortError";
      status.textContent = aborted ? "cancelled" : "";
      if (!aborted) app.showError(e instanceof Error ? e.message : String(e));
    } finally {
      app.learning = null;
      handOver("learn-cancel", "learn-run");
    }
  });
  $("learn-cancel").addEventListener("click", () => app.learning?.abort());

  /** Offer a learned gait file: what it reached against the gaits driving the robot now. */
  const offer = (text: string, o: LearnOptions, current: string, currentName: string) => {
    const fitness = (t: string, p: string): number | null => {
      try {
        const v = (JSON.parse(t) as { primitives: Record<string, { fitness?: number }> }).primitives[p]?.fitness;
        return typeof v === "number" ? v : null;
      } catch {
        return null;
      }
    };
    // The two fitnesses compare only if they come from the same test: trials as long, the same
    // modules broken. Else each says what it was measured on, and that they differ.
    const body = (f: string) => (f ? `broken robot (${f})` : "healthy robot");
    let trial = "";
    try {
      const g = JSON.parse(current) as { failures?: string; learning?: { seconds?: number } };
      const s = g.learning?.seconds;
      const same = s === o.seconds && (g.failures ?? "") === o.failures;
      if (typeof s === "number") trial = same ? ", the same trials" : ` in ${s} s trials of the ${body(g.failures ?? "")}: not the same test`;
    } catch {
      // the default wave: no gait file
    }
    const parts = o.primitives.map((p) => {
      const now = current ? fitness(current, p) : null;
      const got = fitness(text, p);
      return `${p} ${got === null ? "?" : got.toFixed(2)} units${now === null ? "" : ` (${currentName}: ${now.toFixed(2)}${trial})`}`;
    });
    const missing = (app.robot?.primitives ?? []).filter((p) => !o.primitives.includes(p));
    $("learn-compare").textContent =
      `Learned, in ${o.seconds} s trials of the ${body(o.failures)} with ${o.particles} particles × ${o.iterations} iterations: ${parts.join("; ")}. ` +
      `The robot still walks with ${currentName}.` +
      (missing.length ? ` These gaits have no ${missing.join(", ")}: with them the robot cannot ${missing.length > 1 ? "go those ways" : "go that way"} until you learn ${missing.length > 1 ? "them" : "it"}.` : "");
    $("learn-offer").hidden = false;
    pendingText = text;
  };
  $("learn-use").addEventListener("click", () => {
    if (pendingText === null) return;
    $("learn-offer").hidden = true;
    void app.keepGait(pendingText); // the robot walks with them, and they are kept in this browser
    pendingText = null;
  });
  $("learn-discard").addEventListener("click", () => {
    $("learn-offer").hidden = true;
    pendingText = null;
  });
  $("learn-download").addEventListener("click", () => {
    const r = app.robot;
    if (pendingText && r) app.download(`${app.stem()}-learned-gaits.json`, pendingText);
  });

  $("gait-download").addEventListener("click", () => {
    const r = app.robot;
    if (r?.gait) app.download(`${app.stem()}-gaits.json`, r.gait);
  });
  $<HTMLInputElement>("gait-upload").addEventListener("change", async (e) => {
    const f = (e.target as HTMLInputElement).files?.[0];
    if (!f) return;
    app.gaitBefore = app.gait;
    app.gait = { text: await f.text(), source: `uploaded ${f.name}` };
    app.load(); // a gait that does not fit the robot comes back as an error and the old one stays
  });
  $("gait-shipped").addEventListener("click", () => void app.forgetGait());

  return { learned: () => lastLearned, plottedIterations: () => convergence.points(), convergenceTicks: () => convergence.xTicks };
}
