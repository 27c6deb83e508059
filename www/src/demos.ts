// The teaching demos (the thesis's figures): the basic RRT in 2D and 3D boxes and bowls, the
// differential-drive robot among polygons you draw, PSO on Ackley. The core computes in a
// worker (src/demo-worker.ts); this page draws. Each demo is seeded and embeddable:
// demos.html?demo=rrt2d&seed=3&embed=1.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import uPlot from "uplot";
import { downloadUplot } from "./export";
import { isCurrent, PROTOCOL_VERSION, type FromDemo, type ToDemo } from "./protocol";
import { saveBlob } from "./download";

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const q = new URLSearchParams(location.search);
if (q.get("embed") === "1") document.body.classList.add("embed");

// --- calls into the worker -------------------------------------------------------------------
const worker = new Worker(new URL("./demo-worker.ts", import.meta.url), { type: "module" });
let nextId = 0;
const waiting = new Map<number, { resolve: (v: unknown) => void; reject: (e: Error) => void }>();
worker.onmessage = (e: MessageEvent<FromDemo>) => {
  const m = e.data;
  if (!isCurrent(m) || m.type === "ready") return;
  const w = waiting.get(m.id);
  waiting.delete(m.id);
  if (m.type === "result") w?.resolve(m.value);
  else w?.reject(new Error(m.message));
};
function call<T>(fn: ToDemo["fn"], ...args: unknown[]): Promise<T> {
  const id = nextId++;
  return new Promise<T>((resolve, reject) => {
    waiting.set(id, { resolve: resolve as (v: unknown) => void, reject });
    worker.postMessage({ v: PROTOCOL_VERSION, type: "call", id, fn, args } satisfies ToDemo);
  });
}

interface Tree { points: number[]; parents: number[]; path: number[]; reached: boolean; iterations: number }
interface Diff { tree: Tree; headings: number[]; motions: number[][]; coverage_percent: number; robot_size: number }
interface Trace { dim: number; best: number[]; positions: number[][]; best_point: number[] }

type Demo = "rrt2d" | "rrt3d" | "diff" | "pso";
const DEMOS: Demo[] = ["rrt2d", "rrt3d", "diff", "pso"];
let demo: Demo = DEMOS.includes(q.get("demo") as Demo) ? (q.get("demo") as Demo) : "rrt2d";
const seedBox = $<HTMLInputElement>("seed");
seedBox.value = String(Math.max(0, Math.floor(Number(q.get("seed") ?? 1)) || 0));
const seed = () => Math.max(0, Math.floor(Number(seedBox.value)) || 0);
const status = (s: string) => ($("status").textContent = s);
/** What the demo shows now: iterations done, and where "run" goes. */
let shown = 0;
let target = 200;
let running = 0;

function syncUrl() {
  const u = new URLSearchParams({ demo, seed: String(seed()) });
  if (q.get("embed")) u.set("embed", q.get("embed")!);
  history.replaceState(null, "", `${location.pathname}?${u}`);
}

// --- 2D drawing ----------------------------------------------------------------------------------
const canvas = $<HTMLCanvasElement>("canvas");
const ctx = canvas.getContext("2d")!;
const W = canvas.width;
/** World units (0..100) to canvas pixels, y up. */
const px = (x: number) => (x / 100) * W;
const py = (y: number) => W - (y / 100) * W;

function drawTree2d(t: Tree, colour = "#3d7bd9") {
  ctx.strokeStyle = colour;
  ctx.lineWidth = 1;
  ctx.beginPath();
  t.parents.forEach((p, i) => {
    if (p < 0) return;
    ctx.moveTo(px(t.points[2 * p]), py(t.points[2 * p + 1]));
    ctx.lineTo(px(t.points[2 * i]), py(t.points[2 * i + 1]));
  });
  ctx.stroke();
  ctx.fillStyle = "#1d2330";
  for (let i = 0; i < t.parents.length; i++) ctx.fillRect(px(t.points[2 * i]) - 1.5, py(t.points[2 * i + 1]) - 1.5, 3, 3);
  // The root, where the tree starts: a marked dot with its name, visible before any iteration.
  if (t.parents.length > 0) {
    const [x, y] = [px(t.points[0]), py(t.points[1])];
    ctx.beginPath();
    ctx.arc(x, y, 6, 0, 2 * Math.PI);
    ctx.fill();
    ctx.font = "12px system-ui, sans-serif";
    ctx.fillText("start", x + 9, y + 4);
  }
}

function drawPath2d(t: Tree) {
  if (t.path.length < 2) return;
  ctx.strokeStyle = t.reached ? "#2f9e5b" : "#e0a526";
  ctx.lineWidth = 3;
  ctx.beginPath();
  t.path.forEach((v, k) => (k ? ctx.lineTo : ctx.moveTo).call(ctx, px(t.points[2 * v]), py(t.points[2 * v + 1])));
  ctx.stroke();
}

function disc(x: number, y: number, r: number, fill: string) {
  ctx.fillStyle = fill;
  ctx.beginPath();
  ctx.arc(px(x), py(y), (r / 100) * W, 0, 2 * Math.PI);
  ctx.fill();
}

// --- the basic RRT, 2D and 3D -----------------------------------------------------------------
const SCENES = {
  box2: { root: [10, 10], goal: [90, 90, 5], obstacles: [30, 60, 10, 60, 30, 12, 70, 70, 8] },
  bowl2: { root: [50, 60], goal: [20, 90, 5], obstacles: [50, 80, 8] },
  box3: { root: [10, 10, 10], goal: [90, 90, 90, 6], obstacles: [50, 50, 50, 15, 25, 70, 40, 10] },
  bowl3: { root: [50, 50, 60], goal: [25, 50, 92, 6], obstacles: [50, 50, 80, 10] },
};
const region = () => $<HTMLSelectElement>("region").value as "box" | "bowl";

async function rrt2d(n: number) {
  const s = SCENES[`${region()}2`];
  const t = await call<Tree>("basicRrt", 2, region(), 100, new Float64Array(s.obstacles), new Float64Array(s.goal), new Float64Array(s.root), n, BigInt(seed()), false);
  ctx.clearRect(0, 0, W, W);
  ctx.fillStyle = "#f3f5f8";
  if (region() === "box") ctx.fillRect(0, 0, W, W);
  else {
    ctx.beginPath();
    ctx.arc(px(50), py(100), W / 2, 0, Math.PI);
    ctx.fill();
  }
  for (let i = 0; i < s.obstacles.length; i += 3) disc(s.obstacles[i], s.obstacles[i + 1], s.obstacles[i + 2], "#9aa3af");
  disc(s.goal[0], s.goal[1], s.goal[2], "rgba(47,158,91,0.35)");
  drawTree2d(t);
  drawPath2d(t);
  status(t.iterations === 0 ? "0 iterations, 1 vertex, the start: press step or run to grow the tree" : `${t.iterations} iterations, ${t.parents.length} vertices${t.reached ? ", goal reached" : ""}`);
  return t;
}

let three: { renderer: THREE.WebGLRenderer; scene: THREE.Scene; camera: THREE.PerspectiveCamera; controls: OrbitControls; content: THREE.Group } | null = null;
function view3d() {
  if (three) return three;
  const host = $("view3d");
  const renderer = new THREE.WebGLRenderer({ antialias: true });
  renderer.setSize(560, 560);
  host.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xffffff);
  const camera = new THREE.PerspectiveCamera(45, 1, 1, 1000);
  camera.position.set(210, 150, 130);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(50, 50, -50); // the world (50, 50, 50), z up
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 2));
  const content = new THREE.Group();
  content.rotation.x = -Math.PI / 2; // z up
  scene.add(content);
  const loop = () => {
    controls.update();
    renderer.render(scene, camera);
    requestAnimationFrame(loop);
  };
  requestAnimationFrame(loop);
  three = { renderer, scene, camera, controls, content };
  return three;
}

async function rrt3d(n: number) {
  const s = SCENES[`${region()}3`];
  const t = await call<Tree>("basicRrt", 3, region(), 100, new Float64Array(s.obstacles), new Float64Array(s.goal), new Float64Array(s.root), n, BigInt(seed()), false);
  const v = view3d();
  v.content.clear();
  const edges: number[] = [];
  t.parents.forEach((p, i) => {
    if (p >= 0) edges.push(...t.points.slice(3 * p, 3 * p + 3), ...t.points.slice(3 * i, 3 * i + 3));
  });
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.Float32BufferAttribute(edges, 3));
  v.content.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0x3d7bd9 })));
  if (t.path.length > 1) {
    const pg = new THREE.BufferGeometry().setFromPoints(t.path.map((k) => new THREE.Vector3(t.points[3 * k], t.points[3 * k + 1], t.points[3 * k + 2])));
    v.content.add(new THREE.Line(pg, new THREE.LineBasicMaterial({ color: t.reached ? 0x2f9e5b : 0xe0a526 })));
  }
  const ball = (c: number[], colour: number, opacity: number) => {
    const m = new THREE.Mesh(new THREE.SphereGeometry(c[3], 24, 16), new THREE.MeshStandardMaterial({ color: colour, transparent: true, opacity }));
    m.position.set(c[0], c[1], c[2]);
    v.content.add(m);
  };
  for (let i = 0; i < s.obstacles.length; i += 4) ball(s.obstacles.slice(i, i + 4), 0x9aa3af, 0.8);
  ball(s.goal, 0x2f9e5b, 0.4);
  const frame =
    region() === "box"
      ? new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.BoxGeometry(100, 100, 100)), new THREE.LineBasicMaterial({ color: 0x6b7480 }))
      : new THREE.Mesh(new THREE.SphereGeometry(50, 32, 16, 0, 2 * Math.PI, Math.PI / 2, Math.PI / 2), new THREE.MeshBasicMaterial({ color: 0x6b7480, wireframe: true, transparent: true, opacity: 0.25 }));
  if (region() === "box") frame.position.set(50, 50, 50);
  else {
    frame.rotation.x = Math.PI / 2; // the lower hemisphere of a ball whose rim is at z = 100
    frame.position.set(50, 50, 100);
  }
  v.content.add(frame);
  status(t.iterations === 0 ? "0 iterations, 1 vertex, the start: press step or run to grow the tree" : `${t.iterations} iterations, ${t.parents.length} vertices${t.reached ? ", goal reached" : ""}`);
  return t;
}

// --- differential drive ------------------------------------------------------------------------
const mapBox = $<HTMLTextAreaElement>("map-text");
let polygon: [number, number][] = [];
/** The map's file name in error messages: an uploaded file's, else the drawn map. */
let mapFile = "drawn.map";

/** What the map's readable lines say (the core reads them; drawn before the map is valid). */
interface MapSketch { size: [number, number]; start: [number, number, number] | null; goal: [number, number] | null; obstacles: [number, number][][] }

async function diff(n: number) {
  const m = await call<MapSketch>("mapSketch", mapBox.value);
  ctx.clearRect(0, 0, W, W);
  ctx.fillStyle = "#f3f5f8";
  ctx.fillRect(0, 0, W, W);
  ctx.fillStyle = "#9aa3af";
  for (const o of m.obstacles) {
    ctx.beginPath();
    o.forEach(([x, y], i) => (i ? ctx.lineTo : ctx.moveTo).call(ctx, px(x), py(y)));
    ctx.closePath();
    ctx.fill();
  }
  if (polygon.length) {
    ctx.strokeStyle = "#d9453d";
    ctx.beginPath();
    polygon.forEach(([x, y], i) => (i ? ctx.lineTo : ctx.moveTo).call(ctx, px(x), py(y)));
    ctx.stroke();
  }
  if (m.goal) {
    ctx.fillStyle = "rgba(47,158,91,0.35)";
    ctx.fillRect(px(m.goal[0] - 2.5), py(m.goal[1] + 2.5), (5 / 100) * W, (5 / 100) * W);
  }
  try {
    const d = await call<Diff>("diffDrive", mapBox.value, mapFile, n, BigInt(seed()), 0.05);
    $("map-error").textContent = "";
    ctx.strokeStyle = "#3d7bd9";
    ctx.lineWidth = 1;
    for (const mo of d.motions) {
      if (mo.length < 4) continue;
      ctx.beginPath();
      for (let i = 0; i < mo.length; i += 2) (i ? ctx.lineTo : ctx.moveTo).call(ctx, px(mo[i]), py(mo[i + 1]));
      ctx.stroke();
    }
    // The path, as the arcs the robot drives, and the robot at its end.
    ctx.strokeStyle = d.tree.reached ? "#2f9e5b" : "#e0a526";
    ctx.lineWidth = 3;
    for (const v of d.tree.path.slice(1)) {
      const mo = d.motions[v];
      ctx.beginPath();
      for (let i = 0; i < mo.length; i += 2) (i ? ctx.lineTo : ctx.moveTo).call(ctx, px(mo[i]), py(mo[i + 1]));
      ctx.stroke();
    }
    const end = d.tree.path[d.tree.path.length - 1] ?? 0;
    robotAt(d.tree.points[2 * end], d.tree.points[2 * end + 1], d.headings[end], d.robot_size);
    robotAt(d.tree.points[0], d.tree.points[1], d.headings[0], d.robot_size);
    status(`${d.tree.iterations} iterations, ${d.tree.parents.length} vertices, coverage ${d.coverage_percent.toFixed(1)} %${d.tree.reached ? ", goal reached" : ", goal not reached"}`);
    return d;
  } catch (e) {
    // A malformed map: its error, with its line, as text.
    $("map-error").textContent = e instanceof Error ? e.message : String(e);
    status("the map has an error");
    return null;
  }
}
function robotAt(x: number, y: number, phi: number, size: number) {
  ctx.save();
  ctx.translate(px(x), py(y));
  ctx.rotate(-phi);
  ctx.strokeStyle = "#1d2330";
  ctx.lineWidth = 1.5;
  const s = (size / 100) * W;
  ctx.strokeRect(-s / 2, -s / 2, s, s);
  ctx.beginPath();
  ctx.moveTo(0, 0);
  ctx.lineTo(s / 2, 0);
  ctx.stroke();
  ctx.restore();
}
canvas.addEventListener("click", async (e) => {
  if (demo !== "diff") return;
  // Whole units: as fine as a drawing by hand needs, and map files stay readable.
  const r = canvas.getBoundingClientRect();
  const x = Math.round(((e.clientX - r.left - canvas.clientLeft) / canvas.clientWidth) * 100);
  const y = Math.round(100 - ((e.clientY - r.top - canvas.clientTop) / canvas.clientHeight) * 100);
  const mode = (document.querySelector('input[name="click"]:checked') as HTMLInputElement).value;
  // The core edits the map's text, so the editor writes what the parser reads.
  if (mode === "obstacle") polygon.push([x, y]);
  else if (mode === "start") mapBox.value = await call<string>("mapSetStart", mapBox.value, x, y, 0);
  else mapBox.value = await call<string>("mapSetGoal", mapBox.value, x, y);
  void show(shown);
});
$("close-polygon").addEventListener("click", async () => {
  if (polygon.length >= 3) mapBox.value = await call<string>("mapAddObstacle", mapBox.value, new Float64Array(polygon.flat()));
  polygon = [];
  void show(shown);
});
mapBox.addEventListener("input", () => void show(shown));
async function loadMap(name: string) {
  mapBox.value = (await call<string | undefined>("shippedMapText", name)) ?? "";
  mapFile = "drawn.map";
  polygon = [];
}
// A map file from disk: its text goes in the editor; a malformed one shows its error at its line.
$<HTMLInputElement>("map-upload").addEventListener("change", async (e) => {
  const f = (e.target as HTMLInputElement).files?.[0];
  if (!f) return;
  mapBox.value = await f.text();
  mapFile = f.name;
  polygon = [];
  void show(shown);
});
$<HTMLSelectElement>("map").addEventListener("change", async (e) => {
  await loadMap((e.target as HTMLSelectElement).value);
  void show(shown);
});

// --- PSO on Ackley ----------------------------------------------------------------------------
let contour: ImageData | null = null;
let curve: uPlot | null = null;
async function pso(n: number) {
  const particles = Math.max(2, Number($<HTMLInputElement>("particles").value) || 20);
  if (!contour) {
    const N = W;
    const values = await call<Float64Array>("ackleyGrid", N, 32.768);
    contour = ctx.createImageData(N, N);
    let max = 0;
    for (const v of values) max = Math.max(max, v);
    for (let j = 0; j < N; j++)
      for (let i = 0; i < N; i++) {
        const v = values[j * N + i] / max;
        const o = ((N - 1 - j) * N + i) * 4;
        // Low is dark blue, high is pale; contour bands every 1/12 of the range.
        const band = Math.floor(v * 12) % 2 ? 0.92 : 1;
        contour.data[o] = (40 + 200 * v) * band;
        contour.data[o + 1] = (70 + 170 * v) * band;
        contour.data[o + 2] = (140 + 110 * v) * band;
        contour.data[o + 3] = 255;
      }
  }
  ctx.putImageData(contour, 0, 0);
  const t2 = await call<Trace>("psoAckley", 2, particles, Math.max(1, n), BigInt(seed()), true);
  const pos = t2.positions[Math.max(0, Math.min(n, t2.positions.length) - 1)] ?? [];
  const to = (v: number) => ((v + 32.768) / 65.536) * W;
  ctx.fillStyle = "#d9453d";
  for (let i = 0; i < pos.length; i += 2) ctx.fillRect(to(pos[i]) - 3, W - to(pos[i + 1]) - 3, 6, 6);
  ctx.strokeStyle = "#fff";
  ctx.strokeRect(to(t2.best_point[0]) - 5, W - to(t2.best_point[1]) - 5, 10, 10);
  // Beside it, the 32-D run's convergence.
  const t32 = await call<Trace>("psoAckley", 32, particles, Math.max(1, n), BigInt(seed()), false);
  const x = t32.best.map((_, i) => i + 1);
  const data: uPlot.AlignedData = [x, t32.best, t2.best];
  if (!curve)
    curve = new uPlot(
      {
        width: 400,
        height: 260,
        title: "best Ackley value per iteration",
        scales: { x: { time: false }, y: { distr: 3 } },
        axes: [{ label: "iteration" }, {}],
        series: [{}, { label: "32-D", stroke: "#3d7bd9", width: 2 }, { label: "2-D", stroke: "#d9453d", width: 2 }],
      },
      data,
      $("curve"),
    );
  else curve.setData(data);
  status(`${n} iterations: best ${t2.best.at(-1)?.toExponential(2)} in 2-D, ${t32.best.at(-1)?.toFixed(3)} in 32-D`);
  return t2;
}

// --- step, run, reset ----------------------------------------------------------------------------
async function show(n: number) {
  shown = n;
  if (demo === "rrt2d") return rrt2d(n);
  if (demo === "rrt3d") return rrt3d(n);
  if (demo === "diff") return diff(n);
  return pso(n);
}

function select(d: Demo) {
  demo = d;
  // A map's error belongs to the differential-drive demo (shown again when it is).
  if (d !== "diff") $("map-error").textContent = "";
  running++;
  for (const b of document.querySelectorAll<HTMLButtonElement>("[data-demo]")) {
    const on = b.dataset.demo === d;
    b.classList.toggle("active", on);
    // Tabs: the selected one in the tab order, the others reached by the arrow keys.
    b.setAttribute("aria-selected", String(on));
    b.tabIndex = on ? 0 : -1;
  }
  $("demo-panel").setAttribute("aria-labelledby", `tab-${d}`);
  for (const p of document.querySelectorAll<HTMLElement>("#legend [data-demos]")) p.hidden = !p.dataset.demos!.split(" ").includes(d);
  $("rrt-controls").classList.toggle("shown", d === "rrt2d" || d === "rrt3d");
  $("diff-controls").classList.toggle("shown", d === "diff");
  $("pso-controls").classList.toggle("shown", d === "pso");
  mapBox.classList.toggle("shown", d === "diff");
  $("view3d").classList.toggle("shown", d === "rrt3d");
  canvas.classList.toggle("hidden", d === "rrt3d");
  $("curve").style.display = d === "pso" ? "" : "none";
  for (const id of ["curve-svg", "curve-png"]) $(id).hidden = d !== "pso";
  target = d === "diff" ? Number($<HTMLInputElement>("diff-iterations").value) : d === "pso" ? Number($<HTMLInputElement>("pso-iterations").value) : 200;
  syncUrl();
  void show(d === "pso" ? 1 : 0);
}

/** Animate from what is shown to `to`, a few iterations per frame. */
async function runTo(to: number) {
  const me = ++running;
  const per = Math.max(1, Math.round(to / 60));
  for (let n = shown; n < to && me === running; ) {
    n = Math.min(to, n + per);
    await show(n);
    await new Promise(requestAnimationFrame);
  }
  if (me === running) (window as unknown as { demoDone?: number }).demoDone = shown;
}

const tabs = [...document.querySelectorAll<HTMLButtonElement>("[data-demo]")];
for (const b of tabs) b.addEventListener("click", () => select(b.dataset.demo as Demo));
// The tab list's keys (ARIA's tabs pattern): ← → move between the demos, Home and End to the ends.
document.querySelector('[role="tablist"]')!.addEventListener("keydown", (e) => {
  const k = (e as KeyboardEvent).key;
  const i = tabs.findIndex((b) => b.dataset.demo === demo);
  const j = k === "ArrowRight" ? (i + 1) % tabs.length : k === "ArrowLeft" ? (i + tabs.length - 1) % tabs.length : k === "Home" ? 0 : k === "End" ? tabs.length - 1 : -1;
  if (j < 0) return;
  e.preventDefault();
  select(tabs[j].dataset.demo as Demo);
  tabs[j].focus();
});
for (const b of document.querySelectorAll<HTMLButtonElement>("[data-target]"))
  b.addEventListener("click", () => {
    target = Number(b.dataset.target);
    void runTo(target);
  });
$("step").addEventListener("click", () => {
  running++;
  void show(shown + 1);
});
$("run").addEventListener("click", () => {
  if (demo === "diff") target = Number($<HTMLInputElement>("diff-iterations").value);
  if (demo === "pso") target = Number($<HTMLInputElement>("pso-iterations").value);
  void runTo(target);
});
$("reset").addEventListener("click", () => {
  running++;
  void show(demo === "pso" ? 1 : 0);
});
$("region").addEventListener("change", () => void show(shown));
// The drawing as a PNG: the 2D canvas, or the 3D view (drawn again just before reading it).
$("png").addEventListener("click", () => {
  let c: HTMLCanvasElement = canvas;
  if (demo === "rrt3d" && three) {
    three.renderer.render(three.scene, three.camera);
    c = three.renderer.domElement;
  }
  c.toBlob((b) => b && saveBlob(b, `cosmo-${demo}-seed${seed()}-${shown}.png`), "image/png");
});
// The PSO demo's convergence curve, as SVG or PNG.
for (const kind of ["svg", "png"] as const)
  $(`curve-${kind}`).addEventListener("click", () => {
    if (curve) void downloadUplot(curve, kind, `cosmo-pso-seed${seed()}-convergence`, "best Ackley value per iteration", "iteration", "best value (log)");
  });
seedBox.addEventListener("change", () => {
  syncUrl();
  void show(shown);
});

// For tests: what the demo shows.
(window as unknown as { demos: unknown }).demos = { shown: () => shown, status: () => $("status").textContent };

await loadMap("open");
select(demo);
