// The Recover panel (A5): the core's state machine here, its plans and learning runs in the
// pool; a timeline of the steps against the threshold; detached modules leave the robot in 3D
// and the detached robot takes over.
import { $, handOver, type App } from "../app";
import { PROTOCOL_VERSION } from "../protocol";
import { recoverInPool, type RecoverOptions, type RecoveryStep } from "../recover";
import { timeline } from "../timeline";
import { downloadPng, downloadSvg } from "../boxplot";
import { duration, estimate, recordRate } from "../cost";

/** One phase A5 may go through; `work`: the module-seconds it simulates at most. */
interface Phase {
  label: string;
  /** How a step of the core's report is this phase (healthy plans are counted apart). */
  match: (s: RecoveryStep) => boolean;
  healthy?: number;
  work: number;
}

/** Every phase a recovery of `o` may run, in order (it stops at the first plan reaching the
 * threshold, and a round that does not raise coverage ends its phase). */
function phases(o: RecoverOptions, modules: number, primitives: number): Phase[] {
  const plan = o.planIterations * o.expansions * primitives * o.seconds * modules;
  const learn = o.particles * o.learnIterations * primitives * o.seconds * modules;
  const out: Phase[] = [];
  const healthyRuns = o.threshold === undefined ? (o.healthyRuns ?? 3) : 0;
  for (let k = 1; k <= healthyRuns; k++) out.push({ label: `healthy baseline ${k} of ${healthyRuns}`, match: () => false, healthy: k, work: plan });
  for (const detached of [false, true]) {
    if (detached) out.push({ label: "detach the broken modules", match: (s) => s.step === "detach", work: 0 });
    out.push({ label: detached ? "plan the detached robot" : "plan the broken robot", match: (s) => s.step === "plan" && s.detached === detached && s.round === 0, work: plan });
    for (let r = 1; r <= o.rounds; r++) {
      const d = detached ? ", detached" : "";
      out.push({ label: `re-learn round ${r}${d}`, match: (s) => s.step === "relearn" && s.detached === detached && s.round === r, work: learn });
      out.push({ label: `plan after round ${r}${d}`, match: (s) => s.step === "plan" && s.detached === detached && s.round === r, work: plan });
    }
  }
  return out;
}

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
  /** Plans of the last recovery answered from this tab's earlier plans. */
  let reused = 0;
  const buttons = ["rec-svg", "rec-png", "rec-json"];

  const drawTimeline = (running: string | null) => {
    svg = timeline({ steps, threshold, healthy, running });
    $("rec-timeline").replaceChildren(svg);
  };

  /** The phases of the run under way, and each one's state: done, now, to come, or not needed
   * (passed over: the recovery reached the threshold, or a round raised no coverage). */
  let plan: Phase[] = [];
  let states: string[] = [];
  const drawPhases = (running: boolean) => {
    const done = plan.map((ph) => (ph.healthy !== undefined ? ph.healthy <= healthy.length : steps.some(ph.match)));
    const last = done.lastIndexOf(true);
    const now = plan.findIndex((_, i) => i > last && !done[i]);
    states = plan.map((_, i) => (done[i] ? "done" : i < last || !running ? "not needed" : i === now ? "now" : "to come"));
    $("rec-phases").replaceChildren(
      ...plan.map((ph, i) => {
        const li = document.createElement("li");
        li.textContent = `${ph.label}: ${states[i]}`;
        li.className = `phase ${states[i].replace(/ /g, "-")}`;
        if (states[i] === "now") li.setAttribute("aria-current", "step");
        return li;
      }),
    );
  };
  /** The module-seconds of the phases in state `s`. */
  const workIn = (...s: string[]) => plan.reduce((a, ph, i) => a + (s.includes(states[i]) ? ph.work : 0), 0);
  /** The share of the work done, the phase under way counted by `fraction`. */
  const progress = (fraction: number) => {
    const total = workIn("done", "now", "to come");
    return total > 0 ? (workIn("done") + fraction * workIn("now")) / total : 0;
  };
  const showEstimate = () => {
    const robot = app.robot;
    if (!robot) return;
    const o = options();
    const all = phases(o, robot.modules, robot.primitives.length);
    const work = all.reduce((a, ph) => a + ph.work, 0);
    $("rec-estimate").textContent = `Cost: at most ${all.filter((p) => p.label.includes("plan") || p.healthy).length} plans and ${all.filter((p) => p.label.startsWith("re-learn")).length} re-learnings, ${estimate(work, pool.size).text}.`;
  };
  for (const id of ["rec-iterations", "rec-expansions", "rec-seconds", "rec-learn", "rec-particles", "rec-rounds", "rec-threshold", "rec-margin"]) $(id).addEventListener("input", showEstimate);
  app.listen((m) => m.type === "loaded" && !app.recovering && showEstimate());

  const options = (): RecoverOptions => {
    const num = (id: string) => Number($<HTMLInputElement>(id).value);
    const t = $<HTMLInputElement>("rec-threshold").value.trim();
    const margin = $<HTMLInputElement>("rec-margin").value.trim();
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
      ...(margin === "" ? {} : { marginPercent: Number(margin) }),
    };
  };

  $("rec-run").addEventListener("click", async () => {
    const robot = app.robot;
    if (!robot || app.recovering || app.planning || app.learning || app.routing) return;
    if (!app.fieldsValid("recover")) return;
    if (!robot.gait) return app.showError("this robot has no gaits to recover with: learn them first (Learn gaits)");
    const o = options();
    if (!o.failures) return app.showError("break at least one module first: click modules to cycle healthy → fix-joint → free-joint");
    const run = (app.recovering = new AbortController());
    report = null;
    stem = app.stem();
    reused = 0;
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
    plan = phases(o, robot.modules, robot.primitives.length);
    drawPhases(true);
    const bar = $<HTMLProgressElement>("rec-progress");
    bar.value = 0;
    /** Progress and time left: the share of the most work the phases may take (they stop
     * early once the threshold is reached, so the time left is at most). */
    const tell = (what: string, fraction: number) => {
      const share = progress(fraction);
      bar.value = share;
      const secs = (performance.now() - started) / 1000;
      const left = share > 0.01 ? ` · at most ${duration((secs / share) * (1 - share))} left` : "";
      status.textContent = `${what} · ${secs.toFixed(0)} s${left}`;
    };
    // The steps so far, from a request or a result: the detachment, once among them, takes the
    // modules that leave out of the robot in 3D.
    const sawSteps = (now: RecoveryStep[]) => {
      const before = steps.some((s) => s.step === "detach");
      steps = now;
      const detach = now.find((s) => s.step === "detach");
      if (detach && !before && detach.step === "detach") {
        // Modules that leave their place: broken ones detached or substituted, and healthy
        // ones moving into a substituted one's cell (they reappear there in the detached
        // robot). Broken modules kept (removing them would split the robot) stay.
        const leaving = (detach.fates as { fate: string }[]).flatMap((f, m) => (["detached", "substituted", "moved"].includes(f.fate) ? [m] : []));
        view.leave(leaving);
        lastLeaving = leaving;
      }
    };
    try {
      report = await recoverInPool(robot.text, robot.name, robot.gait, o, pool, {
        onRequest: (r, now) => {
          sawSteps(now);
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
          sawSteps(now);
          if (r.type === "plan" && r.phase === "healthy") healthy.push(result as number);
          drawPhases(true);
          tell(phase, 0);
        },
        onReused: (c) => (reused++, tell(`${phase}: the same plan ran before in this tab (${c.toFixed(2)} %), not run again`, 1)),
        onPlanProgress: (p) => tell(`${phase}: iteration ${p.done}/${p.total} · coverage ${p.coverage.toFixed(2)} %`, p.done / p.total),
        onLearnProgress: (p) => tell(`${phase}: ${p.primitive} ${p.iteration}/${p.iterations} · ${p.done}/${p.total} iterations`, p.done / p.total),
      }, run.signal);
      const rep = JSON.parse(report) as { outcome: string; steps: RecoveryStep[]; threshold_percent: number; healthy_coverage_percent: number[]; best_before_detaching_percent: number; best_after_detaching_percent: number | null };
      // The report's steps are all of them: a last step the core's memo answered (a plan of
      // gaits a re-learning did not change) was never asked of the pool, so no result told it.
      steps = rep.steps;
      threshold = rep.threshold_percent;
      healthy = rep.healthy_coverage_percent;
      drawTimeline(null);
      $("rec-outcome").textContent = `Outcome: ${OUTCOMES[rep.outcome] ?? rep.outcome} · best ${rep.best_before_detaching_percent.toFixed(2)} % keeping the broken modules${rep.best_after_detaching_percent !== null ? `, ${rep.best_after_detaching_percent.toFixed(2)} % after detaching` : ""} · threshold ${rep.threshold_percent.toFixed(2)} %`;
      const secs = (performance.now() - started) / 1000;
      status.textContent = `done in ${secs.toFixed(1)} s`;
      bar.value = 1;
      drawPhases(false);
      // The rate from the phases it ran (each at most its budget: a rate on the low side).
      recordRate(workIn("done"), secs);
      showEstimate();
      for (const id of buttons) $<HTMLButtonElement>(id).disabled = false;
    } catch (e) {
      const aborted = run.signal.aborted;
      status.textContent = aborted ? "cancelled" : "";
      drawTimeline(null);
      drawPhases(false);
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
    recovery: () => ({ running: app.recovering !== null, steps, threshold, healthy: [...healthy], report, reused }),
  };
}
