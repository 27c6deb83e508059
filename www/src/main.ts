// The page: the app's state (app.ts) under its panels (panels/), and the render loop. It never
// simulates: the core runs in the workers (src/sim-worker.ts, the pool's eval-worker.ts).
import { $, App } from "./app";
import { barPanel } from "./panels/bar";
import { failuresPanel } from "./panels/failures";
import { learnPanel } from "./panels/learn";
import { planPanel } from "./panels/plan";
import { recoverPanel } from "./panels/recover";
import { hingesPanel } from "./panels/hinges";
import { robotFilePanel } from "./panels/robot-file";
import { introPanel } from "./panels/intro";
import { sharePanel } from "./panels/share";
import { lessonPanel } from "./panels/lesson";
import { gotoPanel } from "./panels/goto";

const params = new URLSearchParams(location.search);
const embed = params.get("embed") === "1";
if (embed) document.body.classList.add("embed");

const app = new App();
// An embed frames its robot to the view (the app keeps its wider view of the floor).
app.view.autoFrame = embed;
const { view, state, pool } = app;
barPanel(app);
failuresPanel(app);
const learn = learnPanel(app);
const plan = planPanel(app);
const recover = recoverPanel(app);
const hinges = hingesPanel(app);
const goto = gotoPanel(app, hinges.route);
robotFilePanel(app);
introPanel(state.lesson !== null);
sharePanel(app, embed);
lessonPanel(app, embed);

// The render loop: draw the latest poses; a status line with time, position and frame rate.
/** `?quality=full` keeps full quality however slow the frames (screenshots, comparisons). */
const fixedQuality = params.get("quality") === "full";
if (fixedQuality) view.fullQuality();
// The view draws only when something changed; the status line and the hinge plot only when a
// new simulated frame came, at a rate that reads (each repaint of the page costs a software
// rasteriser about as much as a frame of the view).
let lastPlotDraw = 0;
let lastStatus = 0;
let fpsFrames = 0;
let fpsStart = performance.now();
let fpsReceived = 0;
let fps = 0;
let plotted = -1;
let shown = -1;
/** A software rasteriser (no GPU) draws at most 20 frames a second, at its lowest quality: each of
 * its frames costs tens of milliseconds of the cores the simulation and the pool's workers need
 * (drawing as fast as it could, SwiftShader took both cores of this machine for 20 frames a
 * second), and the robot moves slowly. `?quality=full` draws every frame at full quality. */
const minFrameMs = view.software && !fixedQuality ? 50 : 0;
let lastDraw = -Infinity;
function frame() {
  const now = performance.now();
  plan.step(now);
  // (A frame comes every 16.7 ms at 60 Hz: 1 ms of slack keeps every third one.)
  if (now - lastDraw >= minFrameMs - 1 && view.render()) {
    fpsFrames++;
    lastDraw = now;
  }
  if (now - fpsStart >= 1000) {
    fps = (fpsFrames * 1000) / (now - fpsStart);
    // Quality adapts only while the simulation sends frames to draw (not while paused).
    const received = app.framesReceived - fpsReceived;
    fpsReceived = app.framesReceived;
    fpsFrames = 0;
    fpsStart = now;
    if (!fixedQuality && !view.software && received >= 20) view.adapt(fps);
  }
  // The hinge plot redraws at most ten times a second: enough to read.
  if (now - lastPlotDraw > 100 && plotted !== app.framesReceived + hinges.fed()) {
    lastPlotDraw = now;
    plotted = app.framesReceived + hinges.fed();
    hinges.draw();
  }
  const f = app.lastFrame;
  if (f && now - lastStatus > 250 && shown !== app.framesReceived) {
    lastStatus = now;
    shown = app.framesReceived;
    const [x, y] = f.position;
    $("status").textContent = `t ${f.time.toFixed(1)} s · (${x.toFixed(2)}, ${y.toFixed(2)}) units · ${state.primitive} ${f.progress.toFixed(2)}${fps > 0 ? ` · ${fps.toFixed(0)} fps` : ""}`;
  }
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);

// For tests and the curious: the latest frame and the panels' results, read-only.
(window as unknown as { cosmo: unknown }).cosmo = {
  frame: () => app.lastFrame && { time: app.lastFrame.time, position: [...app.lastFrame.position], progress: app.lastFrame.progress },
  robot: () => app.robot && { name: app.robot.name, modules: app.robot.modules, hingeStates: [...app.robot.hingeStates] },
  fps: () => fps,
  quality: () => view.quality,
  firstFrameAt: () => app.firstFrameAt,
  screenPoint: (m: number) => view.screenPoint(m),
  moduleAt: (x: number, y: number) => view.pick(x, y),
  learned: learn.learned,
  plottedIterations: learn.plottedIterations,
  convergenceTicks: learn.convergenceTicks,
  poolRestarts: () => pool.restarts,
  /** Send the n-th task from now broken, so that it throws in its worker, a real crash; `times`
   * times in a row (for tests). */
  crashWorkerAtTask: (n: number, times = 1) => pool.crashAtTask(n, times),
  colour: (m: number) => view.colour(m),
  labels: () => view.shownLabels(),
  ...plan.probe,
  groundPoint: (x: number, y: number) => view.groundScreenPoint(x, y),
  drawnCentre: () => view.centreUnits(),
  leaving: recover.leaving,
  ...goto.probe,
  hingeMarks: hinges.marks,
  recovery: recover.recovery,
};
