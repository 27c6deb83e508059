// The Go to panel (method §11): press "go to", click the ground, and the robot plans to that
// point (every plan's tree grows in the pool and is drawn, its path lit), walks the path in a
// world that need not be its model, and plans again where it drifts. A click on a module while it
// walks breaks it (the planner is not told); the robot's detector watches only what its servos
// report, and once it names the failure the hinge plot marks the alarm, the page says what was
// detected and how long after the break, and the robot plans again for its broken self. The core
// drives the route (`RouteSession`); this thread only asks it what comes next and draws.
import { $, handOver, onViewClick, type App } from "../app";
import { growInPool, loadFullCore } from "../plan";
import { PROTOCOL_VERSION } from "../protocol";
import { PRIMITIVE_COLOURS } from "../topview";

type Session = InstanceType<Awaited<ReturnType<typeof loadFullCore>>["RouteSession"]>;

/** What the detector said: module, kind and walk time (s). */
interface Alarm {
  module: number;
  kind: "fix" | "free";
  time_s: number;
}

/** The route report's fields the page reads (the rest is in the JSON it downloads). */
interface Report {
  reached: boolean;
  not_reached: { reason: string; distance?: number; max?: number; what?: string } | null;
  time_s: number;
  distance: number;
  plans: { why: string; path: [number, number][]; model_failures: string; gaits: string; reached_goal: boolean }[];
  legs: unknown[];
  walked: [number, number][];
  detections: { detection: Alarm; correct: boolean; delay_s: number | null }[];
  failures: string;
  fail_at_s: number;
}

const KIND_WORDS = { fix: "stuck (fix-joint)", free: "limp (free-joint)" } as const;

function hexColour(c: string): [number, number, number] {
  const n = parseInt(c.slice(1), 16);
  return [((n >> 16) & 255) / 255, ((n >> 8) & 255) / 255, (n & 255) / 255];
}

/** Why a route ended without its goal, in words (as `cosmo route` says it). */
function notReachedText(n: NonNullable<Report["not_reached"]>): string {
  switch (n.reason) {
    case "no_progress":
      return `the planner found no way closer than ${(n.distance ?? 0).toFixed(2)} units from the goal`;
    case "replans":
      return `${n.max} re-plans did not get there`;
    case "primitives":
      return `${n.max} primitives did not get there`;
    case "diverged":
      return `the walk's simulation diverged: ${n.what}`;
    case "out_of_area":
      return "the goal is outside the 100 × 100 planning area around the robot";
    default:
      return "stopped";
  }
}

export interface GotoHooks {
  /** Feed the hinge plot: per module [actual, commanded], at walk time `t`. */
  hinges(t: number, hinges: ArrayLike<number>): void;
  /** Show module `m` in the hinge plot from now on. */
  watch(m: number): void;
  /** Mark the detector's alarm on the hinge plot. */
  mark(t: number, text: string): void;
  /** A new route: the hinge plot starts over. */
  restart(): void;
}

export function gotoPanel(app: App, hooks: GotoHooks) {
  const { view, pool } = app;
  const status = $("goto-status");
  const said = $("goto-detected");
  const embedSaid = $("embed-goto");
  let armed = false;
  let session: Session | null = null;
  let report: Report | null = null;
  let alarms: (Alarm & { delay: number | null })[] = [];
  let walkedTrail: [number, number][] = [];

  const num = (id: string) => Number($<HTMLInputElement>(id).value);
  const options = (goal: [number, number]) => ({
    goal,
    radius: num("goto-radius"),
    iterations: num("goto-iterations"),
    expansions: num("goto-expansions"),
    seconds: num("goto-seconds"),
    seed: num("goto-seed"),
    world: `friction=${num("goto-friction")},servo-gain=${num("goto-gain")},noise=${num("goto-noise")}`,
  });

  /** An embed's overlay shows what the panel says: the detector's news, then the status. */
  const overlay = () => {
    embedSaid.textContent = [said.textContent, status.textContent].filter(Boolean).join(" — ");
    embedSaid.hidden = embedSaid.textContent === "";
  };
  /** What the detector said (and the break). */
  const say = (text: string) => {
    said.textContent = text;
    overlay();
  };
  const setStatus = (text: string) => {
    status.textContent = text;
    overlay();
  };

  /** A plan's tree in the view, its edges coloured by primitive. */
  const drawTree = (v: Float64Array, prims: string[]) => {
    const n = v.length / 5;
    const edges = new Float64Array(4 * Math.max(0, n - 1));
    const colours = new Float32Array(3 * Math.max(0, n - 1));
    for (let i = 1; i < n; i++) {
      const p = v[5 * i + 2];
      edges.set([v[5 * p], v[5 * p + 1], v[5 * i], v[5 * i + 1]], 4 * (i - 1));
      colours.set(hexColour(PRIMITIVE_COLOURS[prims[v[5 * i + 3]]] ?? "#333333"), 3 * (i - 1));
    }
    view.setTree(edges, colours);
  };
  const drawPath = (points: [number, number][]) => {
    const pe = new Float64Array(4 * Math.max(0, points.length - 1));
    for (let k = 1; k < points.length; k++) pe.set([...points[k - 1], ...points[k]], 4 * (k - 1));
    view.setPath(pe);
  };

  const arm = () => {
    const robot = app.robot;
    if (!robot || app.routing || app.planning || app.learning || app.recovering) return;
    if (!app.fieldsValid("goto")) return;
    if (!robot.gait) return app.showError("this robot has no gaits to walk with: learn them first (Learn gaits)");
    armed = true;
    app.routing = new AbortController();
    handOver("goto-run", "goto-stop");
    setStatus("click the ground where the robot should go");
  };

  const start = async (goal: [number, number]) => {
    const robot = app.robot;
    const run = app.routing;
    if (!robot || !run || !robot.gait) return;
    armed = false;
    report = null;
    alarms = [];
    say("");
    hooks.restart();
    const started = performance.now();
    try {
      const { RouteSession } = await loadFullCore();
      session = new RouteSession(robot.text, robot.name, robot.gait, options(goal));
      app.replaying = true;
      app.send({ v: PROTOCOL_VERSION, type: "pause", paused: true });
      view.setGoal(goal);
      const at = session.position();
      walkedTrail = [[at[0], at[1]]];
      view.setTrail(walkedTrail);
      const dt = session.dt();
      let last = performance.now();
      let plans = 0;
      let shownStates = "";
      for (;;) {
        if (run.signal.aborted) session.cancel();
        const next = session.ask();
        if (next === "done") break;
        if (next === "plan") {
          plans++;
          const planner = session.planner();
          const prims = planner.primitives();
          const why = plans === 1 ? "planning" : "planning again";
          const told = session.told();
          setStatus(`${why}${told ? ` for its broken self (${told})` : ""}…`);
          let drawn = 0;
          try {
            await growInPool(
              planner,
              pool,
              (pl, p) => {
                setStatus(`${why}${told ? ` for its broken self (${told})` : ""}: iteration ${p.done}/${p.total} · ${p.vertices} vertices`);
                if (performance.now() - drawn > 250) {
                  drawTree(pl.vertices(0), prims);
                  drawn = performance.now();
                }
              },
              run.signal,
            );
            drawTree(planner.vertices(0), prims);
            session.planned(planner);
          } finally {
            planner.free();
          }
          const r = JSON.parse(session.report()) as Report;
          const plan = r.plans.at(-1);
          if (plan) drawPath(plan.path);
          last = performance.now();
          continue;
        }
        // Walk: as much simulated time as wall time went by (× the speed), a frame at a time.
        const now = await new Promise<number>((res) => requestAnimationFrame(res));
        const speed = Number($<HTMLSelectElement>("goto-speed").value) || 1;
        const steps = Math.max(1, Math.min(400, Math.round(((now - last) / 1000) * speed / dt)));
        last = now;
        const w = session.walk(steps) as { steps: number; legEnded: boolean; alarms: Alarm[] };
        const t = session.time();
        view.setPoses(session.halfPoses());
        const states = session.hingeStates();
        if (states.join() !== shownStates) {
          shownStates = states.join();
          view.setStates(states);
        }
        hooks.hinges(t, session.hinges());
        const here = session.position();
        walkedTrail.push([here[0], here[1]]);
        if (walkedTrail.length % 10 === 0 || w.legEnded) view.setTrail(walkedTrail);
        if (w.alarms.length) {
          // The core checks each alarm against what broke (module, kind, after the break).
          const r = JSON.parse(session.report()) as Report;
          const b = r.failures ? { module: Number(r.failures.split(":")[0]), kind: r.failures.split(":")[1] as "fix" | "free" } : null;
          for (const d of r.detections.slice(-w.alarms.length)) {
            const a = d.detection;
            alarms.push({ ...a, delay: d.delay_s });
            hooks.mark(a.time_s, `alarm: module ${a.module} ${a.kind}`);
            say(
              `Detected: module ${a.module} ${KIND_WORDS[a.kind]}` +
                (d.correct && d.delay_s !== null ? `, ${d.delay_s.toFixed(1)} s after it broke` : b ? ` (module ${b.module} broke, ${KIND_WORDS[b.kind]})` : ", though nothing broke") +
                ". Planning again for its broken self.",
            );
          }
        }
        if (!w.legEnded) setStatus(`walking: t ${t.toFixed(1)} s · (${here[0].toFixed(1)}, ${here[1].toFixed(1)}) · ${Math.hypot(here[0] - goal[0], here[1] - goal[1]).toFixed(1)} units to go`);
      }
      report = JSON.parse(session.report()) as Report;
      view.setTrail(report.walked);
      const secs = ((performance.now() - started) / 1000).toFixed(0);
      const replans = report.plans.length - 1;
      setStatus(report.reached
        ? `reached the goal in ${report.time_s.toFixed(1)} s of walking · ${report.legs.length} primitives · ${replans} re-plan${replans === 1 ? "" : "s"} (${secs} s here)`
        : `not reached (${report.not_reached ? notReachedText(report.not_reached) : "stopped"}): ${report.distance.toFixed(1)} units short after ${report.time_s.toFixed(1)} s · ${replans} re-plan${replans === 1 ? "" : "s"}`);
      $<HTMLButtonElement>("goto-json").disabled = false;
    } catch (e) {
      setStatus("");
      app.showError(e instanceof Error ? e.message : String(e));
    } finally {
      session?.free();
      session = null;
      app.routing = null;
      handOver("goto-stop", "goto-run");
      $<HTMLButtonElement>("goto-live").disabled = false;
    }
  };

  const breakModule = (m: number) => {
    if (!session) return;
    const kind = $<HTMLSelectElement>("goto-kind").value === "free" ? "free" : "fix";
    try {
      session.breakModule(m, kind);
    } catch (e) {
      return app.showError(e instanceof Error ? e.message : String(e));
    }
    const time = session.time();
    hooks.watch(m);
    hooks.mark(time, `module ${m} broke`);
    say(`Module ${m} broke (${KIND_WORDS[kind]}) at ${time.toFixed(1)} s; the robot has not been told.`);
  };

  $("goto-run").addEventListener("click", arm);
  $("goto-stop").addEventListener("click", () => {
    if (armed) {
      armed = false;
      app.routing = null;
      setStatus("");
      handOver("goto-stop", "goto-run");
    } else app.routing?.abort();
  });
  onViewClick(app, (m, ground) => {
    // A click is not that precise: the goal is the point to a hundredth of a unit (+ 0: never −0).
    const hundredth = (v: number) => Math.round(v * 100) / 100 + 0;
    if (armed && m === null && ground) void start([hundredth(ground[0]), hundredth(ground[1])]);
    else if (session && m !== null) breakModule(m);
  });
  const live = () => {
    if (app.routing) return;
    view.setTrail(null);
    view.setTree(new Float64Array(0), new Float32Array(0));
    view.setPath(null);
    view.setGoal(null);
    app.replaying = false;
    app.send({ v: PROTOCOL_VERSION, type: "pause", paused: app.paused });
    $<HTMLButtonElement>("goto-live").disabled = true;
  };
  $("goto-live").addEventListener("click", live);
  $("goto-json").addEventListener("click", () => {
    if (report) app.download(`${app.stem()}-route.json`, JSON.stringify(report, null, 2) + "\n");
  });
  app.listen((m) => {
    if (m.type !== "loaded") return;
    app.routing?.abort();
    // A link or lesson step with a goal walks there once the robot is built.
    const goal = app.state.goto;
    if (goal && !report && !app.routing && m.robot.gait) {
      app.state.goto = null;
      arm();
      void start(goal);
    }
  });

  return {
    /** What the tests read: the route shown, as the core reports it. */
    probe: {
      route: () =>
        session
          ? { running: true, time: session.time(), told: session.told(), report: JSON.parse(session.report()) as Report, alarms: [...alarms], armed }
          : report && { running: false, report, alarms: [...alarms], armed },
      routeArmed: () => armed,
    },
  };
}
