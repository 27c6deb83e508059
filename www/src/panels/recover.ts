// The Recover panel (A5): the core's state machine here, its plans and learning runs in the
// pool; a timeline of the steps against the threshold; detached modules leave the robot in 3D
// and the detached robot takes over.
import { $, handOver, type App } from "../app";
import { PROTOCOL_VERSION } from "../protocol";
import { recoverInPool, type RecoverOptions, type RecoveryStep } from "../recover";
import { timeline } from "../timeline";
import { downloadPng, downloadSvg } from "../boxplot";

const OUTCOMES: Record<string, string> = {
  healthy_enough: "healthy enough: the broken robot already reaches the threshold",
  recovered_by_relearning: "recovered by re-learning its gaits",
  recovered_by_detaching: "recovered by detaching the broken modules",
  not_recovered: "not recovered",
};

export function recoverPanel(app: App) {
  const { pool, view } = app;
  let report: string | null = null;
  let steps: RecoveryStep[] = [];
  let threshold: number | null = null;
  let healthy: number[] = [];
  let svg: SVGSVGElement | null = null;
  /** The recovered robot's name for the downloads (after a detach the view shows another robot). */
  let stem = "robot";
  /** The modules the last detaching sent out of the robot (tests read it). */
  let lastLeaving: number[] = [];
  const buttons = ["rec-svg", "rec-png", "rec-json"];

  const drawTimeline = (running: string | null) => {
    svg = timeline({ steps, threshold, healthy, running });
    $("rec-timeline").replaceChildren(svg);
  };

  const options = (): RecoverOptions => {
    const num = (id: string) => Number($<HTMLInputElement>(id).value);
    const t = $<HTMLInputElement>("rec-threshold").value.trim();
    return {
      failures: app.failureText(),
      seed: num("rec-seed"),
      planIterations: num("rec-iterations"),
      expansions: num("rec-expansions"),
      seconds: num("rec-seconds"),
      learnIterations: num("rec-learn"),
      particles: num("rec-particles"),
      rounds: num("rec-rounds"),
      ...(t === "" ? {} : { threshold: Number(t) }),
    };
  };

  $("rec-run").addEventListener("click", async () => {
    const robot = app.robot;
    if (!robot || app.recovering || app.planning || app.learning) return;
    if (!app.fieldsValid("recover")) return;
    if (!robot.gait) return app.showError("this robot has no gaits to recover with: learn them first (Learn gaits)");
    const o = options();
    if (!o.failures) return app.showError("break at least one module first: click modules to cycle healthy → fix-joint → free-joint");
    const run = (app.recovering = new AbortController());
    report = null;
    stem = app.stem();
    steps = [];
    healthy = [];
    threshold = o.threshold ?? null;
    handOver("rec-run", "rec-cancel");
    for (const id of buttons) $<HTMLButtonElement>(id).disabled = true;
    $("rec-outcome").textContent = "";
    const status = $("rec-status");
    const started = performance.now();
    let detachedShown = false;
    let phase = "";
    drawTimeline("starting");
    try {
      report = await recoverInPool(robot.text, robot.name, robot.gait, o, pool, {
        onRequest: (r) => {
          phase = r.type === "learn" ? `re-learning (round ${r.round}${r.detached ? ", detached" : ""})` : r.phase === "healthy" ? "healthy plan" : "planning";
          drawTimeline(r.type === "learn" ? "learning" : r.phase === "healthy" ? "healthy" : "planning");
          status.textContent = `${phase}…`;
          // The detached robot takes over in 3D when its first plan starts.
          if (r.type === "plan" && !detachedShown && steps.some((s) => s.step === "detach")) {
            detachedShown = true;
            window.setTimeout(() => {
              app.send({ v: PROTOCOL_VERSION, type: "load", robot: { kind: "text", text: r.robot, file: "detached.robot" }, gait: r.gaits, primitive: app.state.primitive, failures: r.options.failures, failAtS: 0 });
            }, 1600);
          }
        },
        onResult: (r, result, now) => {
          const before = steps.some((s) => s.step === "detach");
          steps = now;
          if (r.type === "plan" && r.phase === "healthy") healthy.push(result as number);
          const detach = now.find((s) => s.step === "detach");
          if (detach && !before && detach.step === "detach") {
            // Modules that leave their place: broken ones detached or substituted, and healthy
            // ones moving into a substituted one's cell (they reappear there in the detached
            // robot). Broken modules kept (removing them would split the robot) stay.
            const leaving = (detach.fates as { fate: string }[]).flatMap((f, m) => (["detached", "substituted", "moved"].includes(f.fate) ? [m] : []));
            view.leave(leaving);
            lastLeaving = leaving;
          }
        },
        onPlanProgress: (p) => (status.textContent = `${phase}: iteration ${p.done}/${p.total} · coverage ${p.coverage.toFixed(2)} % · ${((performance.now() - started) / 1000).toFixed(0)} s`),
        onLearnProgress: (p) => (status.textContent = `${phase}: ${p.primitive} ${p.iteration}/${p.iterations} · ${p.done}/${p.total} iterations · ${((performance.now() - started) / 1000).toFixed(0)} s`),
      }, run.signal);
      const rep = JSON.parse(report) as { outcome: string; threshold_percent: number; healthy_coverage_percent: number[]; best_before_detaching_percent: number; best_after_detaching_percent: number | null };
      threshold = rep.threshold_percent;
      healthy = rep.healthy_coverage_percent;
      drawTimeline(null);
      $("rec-outcome").textContent = `Outcome: ${OUTCOMES[rep.outcome] ?? rep.outcome} · best ${rep.best_before_detaching_percent.toFixed(2)} % keeping the broken modules${rep.best_after_detaching_percent !== null ? `, ${rep.best_after_detaching_percent.toFixed(2)} % after detaching` : ""} · threshold ${rep.threshold_percent.toFixed(2)} %`;
      status.textContent = `done in ${((performance.now() - started) / 1000).toFixed(1)} s`;
      for (const id of buttons) $<HTMLButtonElement>(id).disabled = false;
    } catch (e) {
      const aborted = run.signal.aborted;
      status.textContent = aborted ? "cancelled" : "";
      drawTimeline(null);
      if (!aborted) app.showError(e instanceof Error ? e.message : String(e));
    } finally {
      app.recovering = null;
      handOver("rec-cancel", "rec-run");
    }
  });
  $("rec-cancel").addEventListener("click", () => {
    app.recovering?.abort();
    pool.cancel();
  });
  $("rec-svg").addEventListener("click", () => svg && downloadSvg(svg, `${stem}-recovery.svg`));
  $("rec-png").addEventListener("click", () => svg && void downloadPng(svg, `${stem}-recovery.png`));
  $("rec-json").addEventListener("click", () => report && app.download(`${stem}-recovery.json`, report + "\n"));

  return {
    leaving: () => [...lastLeaving],
    recovery: () => ({ running: app.recovering !== null, steps, threshold, healthy: [...healthy], report }),
  };
}
