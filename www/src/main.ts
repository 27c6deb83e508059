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

const params = new URLSearchParams(location.search);
const embed = params.get("embed") === "1";
if (embed) document.body.classList.add("embed");

const app = new App();
const { view, state, pool } = app;
barPanel(app);
failuresPanel(app);
const learn = learnPanel(app);
const plan = planPanel(app);
const recover = recoverPanel(app);
const hinges = hingesPanel(app);
robotFilePanel(app);
introPanel(state.lesson !== null);
sharePanel(app, embed);
lessonPanel(app, embed);

// The render loop: draw the latest poses; a status line with time, position and frame rate.
/** `?quality=full` keeps full quality however slow the frames (screenshots, comparisons). */
const fixedQuality = params.get("quality") === "full";
let lastPlotDraw = 0;
let fpsFrames = 0;
let fpsStart = performance.now();
let fps = 0;
function frame() {
  plan.step(performance.now());
  view.render();
  fpsFrames++;
  const now = performance.now();
  if (now - fpsStart >= 1000) {
    fps = (fpsFrames * 1000) / (now - fpsStart);
    fpsFrames = 0;
    fpsStart = now;
    if (!fixedQuality) view.adapt(fps);
  }
  // The hinge plot redraws ten times a second: enough to read, cheap for the frame.
  if (now - lastPlotDraw > 100) {
    lastPlotDraw = now;
    hinges.draw();
  }
  const f = app.lastFrame;
  if (f) {
    const [x, y] = f.position;
    $("status").textContent = `t ${f.time.toFixed(1)} s · (${x.toFixed(2)}, ${y.toFixed(2)}) units · ${state.primitive} ${f.progress.toFixed(2)} · ${fps.toFixed(0)} fps`;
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
  learned: learn.learned,
  plottedIterations: learn.plottedIterations,
  poolRestarts: () => pool.restarts,
  /** Kill the worker that gets the n-th task from now, mid-task (a crash, for tests). */
  crashWorkerAtTask: (n: number) => (pool.crashAtDispatch = pool.dispatched + n),
  colour: (m: number) => view.colour(m),
  labels: () => view.shownLabels(),
  ...plan.probe,
  groundPoint: (x: number, y: number) => view.groundScreenPoint(x, y),
  drawnCentre: () => view.centreUnits(),
  leaving: recover.leaving,
  recovery: recover.recovery,
};
