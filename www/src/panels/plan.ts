// The Plan panel: the RRT here, every expansion's primitives in the pool; the tree grows in 3D
// and in the top view; a goal (a click on the ground or the top view) lights the path to its
// nearest vertex, and the robot replays it from the start (the replay bar).
import { $, handOver, onViewClick, type App } from "../app";
import { estimate, recordRate } from "../cost";
import { knownCoverage, planInPool, type Planner, type PlanOptions } from "../plan";
import { PROTOCOL_VERSION, type ReplayData } from "../protocol";
import { PRIMITIVE_COLOURS, TopView } from "../topview";
import { saveBlob } from "../download";

type Goal = { goal: [number, number]; vertex: number; vertices: number[]; primitives: string[]; distance: number };

function hexColour(c: string): [number, number, number] {
  const n = parseInt(c.slice(1), 16);
  return [((n >> 16) & 255) / 255, ((n >> 8) & 255) / 255, (n & 255) / 255];
}

export function planPanel(app: App) {
  const { view, pool } = app;
  const topView = new TopView($("topview"), (p) => {
    if (planner && !app.planning) setGoal(p);
  });
  let planner: Planner | null = null;
  let planPrims: string[] = [];
  let planSettings: PlanOptions | null = null;
  let planGoal: Goal | null = null;
  let lastPlan: { done: number; total: number; vertices: number; coverage: number; seconds: number } | null = null;
  let planDrawn = 0;
  let replayId = 0;
  /** The replay shown: its frames, where it is (frame index, fractional) and whether it plays. */
  let replay: { data: ReplayData; at: number; playing: boolean; last: number; matches: boolean } | null = null;
  const slider = $<HTMLInputElement>("replay-time");
  $<HTMLInputElement>("plan-seed").value = String(app.state.seed);
  const buttons = ["plan-svg", "plan-png", "plan-json"];

  const options = (): PlanOptions => {
    const num = (id: string) => Number($<HTMLInputElement>(id).value);
    return { iterations: num("plan-iterations"), expansions: num("plan-expansions"), seconds: num("plan-seconds"), seed: num("plan-seed"), failures: app.failureText() };
  };

  /** Module-seconds a plan of `o` simulates at most: every move of every iteration, each primitive. */
  const work = (o: PlanOptions) => o.iterations * o.expansions * (app.robot?.primitives.length ?? 0) * o.seconds * (app.robot?.modules ?? 0);
  const showEstimate = () => {
    const o = options();
    $("plan-estimate").textContent = app.robot ? `Cost: at most ${o.iterations * o.expansions} moves of ${o.seconds} s, ${estimate(work(o), pool.size).text}.` : "";
  };
  for (const id of ["plan-iterations", "plan-expansions", "plan-seconds"]) $(id).addEventListener("input", showEstimate);
  app.listen((m) => m.type === "loaded" && showEstimate());

  /** Redraw the tree (3D and top view) and the path. */
  const draw = () => {
    if (!planner) return;
    const v = planner.vertices(0);
    const n = v.length / 5;
    const edges = new Float64Array(4 * Math.max(0, n - 1));
    const colours = new Float32Array(3 * Math.max(0, n - 1));
    for (let i = 1; i < n; i++) {
      const p = v[5 * i + 2];
      edges.set([v[5 * p], v[5 * p + 1], v[5 * i], v[5 * i + 1]], 4 * (i - 1));
      colours.set(hexColour(PRIMITIVE_COLOURS[planPrims[v[5 * i + 3]]] ?? "#333333"), 3 * (i - 1));
    }
    view.setTree(edges, colours);
    if (planGoal) {
      const path = planGoal.vertices;
      const pe = new Float64Array(4 * Math.max(0, path.length - 1));
      for (let k = 1; k < path.length; k++) pe.set([v[5 * path[k - 1]], v[5 * path[k - 1] + 1], v[5 * path[k]], v[5 * path[k] + 1]], 4 * (k - 1));
      view.setPath(pe);
      view.setGoal(planGoal.goal);
    } else {
      view.setPath(null);
      view.setGoal(null);
    }
    topView.draw({ area: [...planner.area()], vertices: v, primitives: planPrims, path: planGoal?.vertices ?? null, goal: planGoal?.goal ?? null });
    planDrawn = performance.now();
  };

  const clear = () => {
    app.planning?.abort();
    planner?.free();
    planner = null;
    planGoal = null;
    lastPlan = null;
    stopReplay();
    view.setTree(new Float64Array(0), new Float32Array(0));
    view.setPath(null);
    view.setGoal(null);
    $("plan-status").textContent = "";
    $("plan-path").textContent = "";
    $<HTMLProgressElement>("plan-progress").value = 0;
    for (const id of buttons) $<HTMLButtonElement>(id).disabled = true;
    const ctx = topView.canvas.getContext("2d");
    ctx?.clearRect(0, 0, topView.canvas.width, topView.canvas.height);
    topView.data = null;
  };

  $("plan-run").addEventListener("click", async () => {
    const robot = app.robot;
    if (!robot || app.planning || app.learning || app.routing) return;
    if (!app.fieldsValid("plan")) return;
    if (!robot.gait) return app.showError("this robot has no gaits to plan with: learn them first (Learn gaits)");
    const o = options();
    clear();
    const run = (app.planning = new AbortController());
    planSettings = o;
    handOver("plan-run", "plan-cancel");
    const status = $("plan-status");
    const bar = $<HTMLProgressElement>("plan-progress");
    status.textContent = "starting…";
    const started = performance.now();
    const restartsBefore = pool.restarts;
    /** Primitives simulated so far (a move ends early at an obstacle or the area's edge). */
    let simulated = 0;
    try {
      const result = await planInPool(robot.text, robot.name, robot.gait, o, pool, (pl, p) => {
        if (!planner) {
          planner = pl;
          planPrims = pl.primitives();
        }
        const secs = (performance.now() - started) / 1000;
        lastPlan = { ...p, seconds: secs };
        simulated = p.propagations;
        bar.value = p.done / p.total;
        const left = p.done > 0 ? (secs / p.done) * (p.total - p.done) : 0;
        status.textContent = `iteration ${p.done}/${p.total} · ${p.vertices} vertices · coverage ${p.coverage.toFixed(2)} % · ${(p.propagations / Math.max(secs, 1e-3)).toFixed(1)} primitives/s · ${left.toFixed(0)} s left`;
        if (performance.now() - planDrawn > 250) draw();
      }, run.signal);
      planner = result;
      planPrims = result.primitives();
      const secs = (performance.now() - started) / 1000;
      const [done, total] = result.iterations();
      // The rate from what was simulated (moves end early at obstacles or the area's edge).
      recordRate(simulated * o.seconds * robot.modules, secs);
      showEstimate();
      lastPlan = { done, total, vertices: result.vertexCount(), coverage: result.coverage(), seconds: secs };
      const restarts = pool.restarts - restartsBefore;
      status.textContent = `${done < total ? "cancelled at" : "done:"} ${done}/${total} iterations in ${secs.toFixed(1)} s · ${result.vertexCount()} vertices · coverage ${result.coverage().toFixed(2)} %${restarts ? ` (${restarts} worker restart${restarts > 1 ? "s" : ""})` : ""}`;
      bar.value = done / total;
      draw();
      // A broken robot's plan beside the healthy robot's at the same budget, if one ran in this
      // tab (a lesson's step 5 before its step 6).
      if (o.failures && done === total) {
        const healthy = await knownCoverage(robot.text, robot.name, robot.gait, { ...o, failures: "" });
        if (healthy !== null) status.textContent += ` · the healthy robot: ${healthy.toFixed(2)} % at this budget (its plan before, in this tab)`;
      }
      for (const id of buttons) $<HTMLButtonElement>(id).disabled = false;
    } catch (e) {
      status.textContent = "";
      app.showError(e instanceof Error ? e.message : String(e));
    } finally {
      app.planning = null;
      handOver("plan-cancel", "plan-run");
    }
  });
  $("plan-cancel").addEventListener("click", () => app.planning?.abort());

  const setGoal = (p: [number, number]) => {
    const robot = app.robot;
    if (!planner || !robot) return;
    const path = planner.path(p[0], p[1]) as Goal & { end: [number, number] };
    planGoal = path;
    draw();
    $("plan-path").textContent = path.primitives.length
      ? `path: ${path.primitives.length} primitive${path.primitives.length === 1 ? "" : "s"} (${path.primitives.join(", ")}) to vertex ${path.vertex}, ${path.distance.toFixed(2)} units from the goal · replaying…`
      : `the root is the vertex nearest the goal (${path.distance.toFixed(2)} units away): nothing to replay`;
    stopReplay();
    if (!path.primitives.length || !planSettings) return;
    app.send({
      v: PROTOCOL_VERSION,
      type: "replay",
      id: ++replayId,
      robotText: robot.text,
      file: robot.name,
      gait: robot.gait,
      options: { seconds: planSettings.seconds, failures: planSettings.failures },
      primitives: path.primitives,
      frameSeconds: 1 / 30,
    });
  };
  onViewClick(app, (m, ground) => {
    if (m === null && ground && planner && !app.planning && !app.routing) setGoal(ground);
  });

  const startReplay = (data: ReplayData) => {
    if (!planGoal || !planner) return;
    const matches = data.end.pose_hash === planner.vertexHash(planGoal.vertex);
    replay = { data, at: 0, playing: true, last: performance.now(), matches };
    app.replaying = true;
    app.send({ v: PROTOCOL_VERSION, type: "pause", paused: true });
    slider.max = String(data.times.length - 1);
    slider.value = "0";
    $("replay-bar").hidden = false;
    $("replay-play").textContent = "pause";
    $("plan-path").textContent =
      $("plan-path").textContent!.replace(" · replaying…", "") +
      (matches ? " · the replay ends on the vertex's state, bit for bit" : ` · the replay ends elsewhere (hash ${data.end.pose_hash})`);
    showFrame();
  };
  function stopReplay() {
    if (!replay) return;
    replay = null;
    app.replaying = false;
    $("replay-bar").hidden = true;
    app.send({ v: PROTOCOL_VERSION, type: "pause", paused: app.paused });
  }
  const showFrame = () => {
    if (!replay) return;
    const d = replay.data;
    const i = Math.min(d.times.length - 1, Math.floor(replay.at));
    view.setPoses(d.poses.subarray(i * d.poseFloats, (i + 1) * d.poseFloats));
    slider.value = String(i);
    let prim = 0;
    while (prim + 1 < d.primitiveStarts.length && d.primitiveStarts[prim + 1] <= i) prim++;
    $("replay-label").textContent = `${d.times[i].toFixed(1)} / ${d.times[d.times.length - 1].toFixed(1)} s · ${prim + 1}/${d.end.primitives.length} ${d.end.primitives[prim]}`;
  };
  /** Advance the replay to wall time `now` (the render loop calls it every frame). */
  const step = (now: number) => {
    if (!replay || !replay.playing) return;
    const d = replay.data;
    const dt = (now - replay.last) / 1000;
    replay.last = now;
    const speed = Number($<HTMLSelectElement>("replay-speed").value) || 1;
    const frameSeconds = d.times.length > 1 ? d.times[1] - d.times[0] : 1;
    replay.at = Math.min(d.times.length - 1, replay.at + (dt * speed) / frameSeconds);
    if (replay.at >= d.times.length - 1) {
      replay.playing = false;
      $("replay-play").textContent = "play";
    }
    showFrame();
  };
  app.listen((m) => {
    if (m.type === "loaded") clear();
    else if (m.type === "replayed" && m.id === replayId) startReplay(m.replay);
    else if (m.type === "error" && m.replay !== undefined) $("plan-path").textContent = `replay failed: ${m.message}`;
  });
  $("replay-play").addEventListener("click", () => {
    if (!replay) return;
    if (!replay.playing && replay.at >= replay.data.times.length - 1) replay.at = 0;
    replay.playing = !replay.playing;
    replay.last = performance.now();
    $("replay-play").textContent = replay.playing ? "pause" : "play";
  });
  slider.addEventListener("input", () => {
    if (!replay) return;
    replay.playing = false;
    $("replay-play").textContent = "play";
    replay.at = Number(slider.value);
    showFrame();
  });
  $("replay-live").addEventListener("click", stopReplay);
  const name = () => app.stem();
  $("plan-svg").addEventListener("click", () => app.download(`${name()}-plan.svg`, topView.svg(), "image/svg+xml"));
  $("plan-png").addEventListener("click", async () => {
    const b = await topView.png();
    if (b) saveBlob(b, `${name()}-plan.png`);
  });
  $("plan-json").addEventListener("click", () => {
    if (planner) app.download(`${name()}-plan.json`, planner.report(planGoal?.goal[0], planGoal?.goal[1]) + "\n");
  });

  return {
    step,
    /** What the tests read. */
    probe: {
      plan: () => lastPlan && { ...lastPlan, running: app.planning !== null },
      planReport: () => planner?.report(planGoal?.goal[0], planGoal?.goal[1]) ?? null,
      topViewPoint: (x: number, y: number) => topView.toClient(x, y),
      /** The top view's type as shown, in CSS pixels. */
      topViewFontPx: () => (topView.fontPx * topView.canvas.getBoundingClientRect().width) / topView.canvas.width,
      planPath: () => planGoal && { vertex: planGoal.vertex, primitives: [...planGoal.primitives], vertices: [...planGoal.vertices] },
      replay: () => replay && { frames: replay.data.times.length, at: replay.at, playing: replay.playing, matches: replay.matches, end: replay.data.end },
      seekReplay: (i: number) => {
        if (!replay) return;
        replay.playing = false;
        replay.at = i;
        showFrame();
      },
    },
  };
}
