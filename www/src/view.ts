// The 3D view: the ground grid in units, lights and shadows, orbit and follow cameras, and the
// robot drawn as its modules' L-shaped halves with the hinge between them, coloured by state.
// It only draws: poses come from the simulation worker.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { CSS2DObject, CSS2DRenderer } from "three/examples/jsm/renderers/CSS2DRenderer.js";
import type { RobotInfo } from "./protocol";

export const STATE_COLOURS: Record<string, number> = {
  healthy: 0x3d7bd9,
  fixed: 0xd9453d,
  free: 0xe0a526,
  locked: 0x7a7f87,
};

/** A hinge state in words, as the labels and the module list say it (colour is not enough). */
export const STATE_WORDS: Record<string, string> = {
  healthy: "healthy",
  fixed: "fix-joint",
  free: "free-joint",
  locked: "locked by a loop",
};

export class View {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera: THREE.PerspectiveCamera;
  readonly controls: OrbitControls;
  /** The physics world is z-up; this group turns it into three's y-up. */
  private readonly world = new THREE.Group();
  private robot = new THREE.Group();
  private halves: THREE.Group[] = [];
  private materials: THREE.MeshStandardMaterial[] = [];
  /** Per module, its label over half A: number and name, and its state when broken. */
  private labels: { object: CSS2DObject; text: string }[] = [];
  private states: string[] = [];
  private readonly labelRenderer = new CSS2DRenderer();
  /** Label every module (else only the broken, the selected and the hovered ones). */
  private allLabels = false;
  /** The module under the mouse pointer, labelled while it is there. */
  private hovered: number | null = null;
  private selected: number | null = null;
  private hingeMaterial = new THREE.MeshStandardMaterial({ color: 0x2b2f36, metalness: 0.4, roughness: 0.5 });
  private sun: THREE.DirectionalLight;
  private unit = 0.105;
  follow = true;
  private lastCentre = new THREE.Vector3();
  /** Frames drawn, for the frame-rate readout. */
  frames = 0;
  /** Rendering quality, 0 (lowest) to QUALITY_STEPS.length − 1; lowered while frames are slow.
   * A software rasteriser starts at the lowest: its full-quality frames take a core for a few
   * frames a second, time the simulation and the pool's workers need (SwiftShader here, with
   * the ground's old physically based material: about 270 ms a frame at full quality, 50 ms at
   * the lowest). */
  quality: number;
  /** Drawn by a software rasteriser (no GPU): main.ts then draws fewer frames. */
  readonly software: boolean;
  /** Something drawn changed since the last frame: only then is the scene drawn again, so a
   * paused robot under a still camera costs no rendering at all. */
  private dirty = true;

  constructor(private readonly host: HTMLElement) {
    // Multisampling costs a software rasteriser (no GPU) four times the fragment work.
    const software = softwareRendering();
    this.software = software;
    this.renderer = new THREE.WebGLRenderer({ antialias: !software });
    this.quality = software ? 0 : QUALITY_STEPS.length - 1;
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2) * QUALITY_STEPS[this.quality].pixels);
    this.renderer.shadowMap.enabled = QUALITY_STEPS[this.quality].shadows;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    host.appendChild(this.renderer.domElement);
    // Labels are HTML over the canvas; they never take the pointer (clicks pick modules).
    const ld = this.labelRenderer.domElement;
    ld.className = "labels";
    ld.setAttribute("aria-hidden", "true");
    host.appendChild(ld);
    // A module's number and name show while the pointer is over it (a mouse: touch has no hover).
    const canvas = this.renderer.domElement;
    canvas.addEventListener("pointermove", (e) => {
      if (e.pointerType === "mouse" && e.buttons === 0) this.hover(this.pick(e.clientX, e.clientY));
    });
    canvas.addEventListener("pointerleave", () => this.hover(null));
    this.scene.background = new THREE.Color(0xeef1f5);
    this.world.rotation.x = -Math.PI / 2;
    this.scene.add(this.world);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 100);
    this.camera.position.set(0.9, 0.8, 1.1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = true;
    // Orbiting, panning, zooming and the damping after them move the camera: draw again.
    this.controls.addEventListener("change", () => (this.dirty = true));
    // Once the user turns or moves the camera, a change of the view's size keeps their view.
    this.controls.addEventListener("start", () => (this.userMoved = true));
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 1.2));
    this.sun = new THREE.DirectionalLight(0xffffff, 2.0);
    this.sun.castShadow = true;
    this.sun.shadow.mapSize.set(1024, 1024);
    const s = this.sun.shadow.camera;
    s.left = -1.5; s.right = 1.5; s.top = 1.5; s.bottom = -1.5; s.near = 0.1; s.far = 10;
    this.scene.add(this.sun, this.sun.target);
    this.world.add(this.robot);
    new ResizeObserver(() => this.resize()).observe(host);
    this.resize();
  }

  /** The ground: a shadow-catching plane and a grid with one line per unit (module edge). */
  private grid: THREE.LineSegments | null = null;
  private ground(unit: number) {
    const old = this.world.getObjectByName("ground");
    if (old) this.world.remove(old);
    const g = new THREE.Group();
    g.name = "ground";
    const size = 200 * unit;
    const plane = new THREE.Mesh(
      new THREE.PlaneGeometry(size, size),
      // Pushed back in depth so the grid lines on it always win. Lambert, not the modules'
      // physically based material: the plane covers most of the view, and a matte floor looks
      // the same either way at under half the fragment cost on a software rasteriser (SwiftShader
      // here, the whole view without shadows: 72 ms a frame against 167 ms).
      new THREE.MeshLambertMaterial({ color: 0xd8dde4, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 4 }),
    );
    plane.receiveShadow = true;
    g.add(plane);
    this.grid = gridLines(unit);
    g.add(this.grid);
    this.world.add(g);
    this.dirty = true;
  }

  /** Build the robot's meshes: per half, its two boxes and the hinge barrel on half A. */
  setRobot(info: RobotInfo) {
    this.world.remove(this.robot);
    this.robot.traverse((o) => {
      if (o instanceof THREE.Mesh) o.geometry.dispose();
    });
    this.robot = new THREE.Group();
    this.halves = [];
    this.materials = [];
    for (const l of this.labels) l.object.element.remove();
    this.labels = [];
    this.selected = null;
    this.unit = info.moduleSize;
    this.ground(info.moduleSize);
    const g = info.halfGeometry;
    for (let m = 0; m < info.modules; m++) {
      const mat = new THREE.MeshStandardMaterial({ color: STATE_COLOURS.healthy, roughness: 0.55 });
      this.materials.push(mat);
      for (let h = 0; h < 2; h++) {
        const half = new THREE.Group();
        half.userData = { module: m, half: h === 0 ? "A" : "B" };
        for (let b = 0; b < 2; b++) {
          const o = (2 * h + b) * 6;
          // A hair smaller than the physics box, so docked neighbours show their seam.
          const box = new THREE.Mesh(
            new THREE.BoxGeometry(2 * g[o + 3] * 0.985, 2 * g[o + 4] * 0.985, 2 * g[o + 5] * 0.985),
            mat,
          );
          box.position.set(g[o], g[o + 1], g[o + 2]);
          box.castShadow = box.receiveShadow = true;
          box.userData = { module: m };
          half.add(box);
        }
        if (h === 0) {
          // The hinge: a barrel along the module's y axis in the notch at the top centre.
          const r = info.moduleSize * 0.16;
          const barrel = new THREE.Mesh(
            new THREE.CylinderGeometry(r, r, info.moduleSize * 0.9, 20),
            this.hingeMaterial,
          );
          barrel.position.set(0, 0, info.moduleSize * 0.25);
          barrel.castShadow = true;
          barrel.userData = { module: m };
          half.add(barrel);
          const el = document.createElement("span");
          el.className = "label";
          const object = new CSS2DObject(el);
          // Well above the module, so that the label (in a small view as large as the module on
          // screen) sits over it, not on it.
          object.position.set(0, 0, info.moduleSize * 1.6);
          half.add(object);
          this.labels.push({ object, text: `${m} ${info.labels[m] ?? ""}`.trim() });
        }
        this.robot.add(half);
        this.halves.push(half);
      }
    }
    this.setStates(info.hingeStates);
    this.world.add(this.robot);
    this.framePending = true;
    this.userMoved = false;
    this.leaving = null;
    this.lastPoses = null;
    this.setTree(new Float64Array(0), new Float32Array(0));
    this.setPath(null);
    this.setGoal(null);
  }

  setStates(states: string[]) {
    this.states = states;
    this.dirty = true;
    states.forEach((s, m) => this.materials[m]?.color.setHex(STATE_COLOURS[s] ?? STATE_COLOURS.healthy));
    this.drawLabels();
  }

  /** Label every module (number and name), or only the broken and the selected ones. */
  setLabels(all: boolean) {
    this.allLabels = all;
    this.drawLabels();
  }

  /** Label module `m` as the one under the pointer, or none. */
  hover(m: number | null) {
    if (m === this.hovered) return;
    this.hovered = m;
    this.drawLabels();
  }

  /** Mark module `m` as selected (from the keyboard's module list), or none. */
  select(m: number | null) {
    if (this.selected !== null) this.materials[this.selected]?.emissive.setHex(0x000000);
    this.selected = m;
    if (m !== null) this.materials[m]?.emissive.setHex(0x3a3a10);
    this.drawLabels();
  }

  private drawLabels() {
    this.dirty = true;
    this.labels.forEach((l, m) => {
      const state = this.states[m] ?? "healthy";
      const broken = state === "fixed" || state === "free";
      const el = l.object.element;
      el.textContent = broken ? `${l.text} · ${STATE_WORDS[state]}` : l.text;
      el.className = `label ${state}${m === this.selected ? " selected" : ""}`;
      l.object.visible = this.allLabels || broken || m === this.selected || m === this.hovered;
    });
  }

  /** The labels shown over the view, as text (for tests). */
  shownLabels(): string[] {
    return this.labels.filter((l) => l.object.visible).map((l) => l.object.element.textContent ?? "");
  }

  /** Place every half (7 floats each: position, then quaternion x, y, z, w). */
  setPoses(p: Float32Array) {
    const c = new THREE.Vector3();
    this.lastPoses = p;
    this.dirty = true;
    const lift = this.leaving ? Math.min(1, (performance.now() - this.leaving.start) / 1500) : 0;
    let n = 0;
    this.halves.forEach((h, i) => {
      const o = 7 * i;
      h.position.set(p[o], p[o + 1], p[o + 2]);
      h.quaternion.set(p[o + 3], p[o + 4], p[o + 5], p[o + 6]);
      if (this.leaving?.modules.has(i >> 1)) {
        h.position.z += lift * 4 * this.unit;
        return;
      }
      c.add(h.position);
      n++;
    });
    if (n) this.lastCentre.copy(c.divideScalar(n));
    if (this.framePending && n && (this.autoFrame || this.frameAsked)) this.frameRobot();
    if (this.leaving) for (const m of this.leaving.modules) if (this.materials[m]) this.materials[m].opacity = 1 - 0.8 * lift;
  }
  private lastPoses: Float32Array | null = null;
  /** Frame the robot at its next poses (a new robot, or "reset view"). */
  private framePending = true;
  /** Frame every new robot to the view, and again when the view's size changes (an embed: the
   * robot is what it shows). The app keeps its wider starting view, the floor around the robot
   * in sight for a plan's goals. */
  autoFrame = false;
  private frameAsked = false;

  /** Back to the starting view of the robot, framed to the view, following it. */
  resetView() {
    this.follow = true;
    this.userMoved = false;
    this.framePending = true;
    this.frameAsked = true;
    if (this.lastPoses) this.setPoses(this.lastPoses);
  }

  /** Point the camera at the robot from the starting direction, as far as fits the robot (its
   * modules' spread and a module around) into the view's narrower angle, with a margin. */
  private frameRobot() {
    this.framePending = false;
    this.frameAsked = false;
    this.world.updateMatrixWorld();
    const c = this.lastCentre;
    let r = 0;
    this.halves.forEach((h) => (r = Math.max(r, h.position.distanceTo(c))));
    r += 0.75 * this.unit;
    const vfov = (this.camera.fov * Math.PI) / 180;
    const hfov = 2 * Math.atan(Math.tan(vfov / 2) * this.camera.aspect);
    const d = (1.15 * r) / Math.sin(Math.min(vfov, hfov) / 2);
    const target = c.clone().applyMatrix4(this.world.matrixWorld);
    const dir = new THREE.Vector3(0.9, 0.8, 1.1).normalize();
    this.controls.target.copy(target);
    this.camera.position.copy(target).addScaledVector(dir, d);
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }
  /** Modules leaving the robot (detached, or moving to substitute): they rise and fade. */
  private leaving: { modules: Set<number>; start: number } | null = null;
  leave(modules: number[]) {
    this.leaving = { modules: new Set(modules), start: performance.now() };
    this.dirty = true;
    for (const m of modules) {
      const mat = this.materials[m];
      if (!mat) continue;
      mat.transparent = true;
      mat.color.setHex(0x9aa3ad);
      mat.needsUpdate = true;
    }
  }

  /** The planning tree on the ground: edges as (x0, y0, x1, y1) in units, coloured per edge
   * (r, g, b each 0–1). Long edges are cut into pieces of at most a unit (see `gridLines`). */
  private tree: THREE.LineSegments | null = null;
  private path: THREE.LineSegments | null = null;
  private goal: THREE.Mesh | null = null;
  setTree(edges: Float64Array, colours: Float32Array) {
    this.tree = this.replaceLines(this.tree, edges, colours, 0.002);
  }
  /** The path to the goal, drawn over the tree. */
  setPath(edges: Float64Array | null) {
    const n = edges ? edges.length / 4 : 0;
    const c = new Float32Array(3 * n).fill(0);
    for (let i = 0; i < n; i++) c.set([1, 0.1, 0.55], 3 * i);
    this.path = this.replaceLines(this.path, edges ?? new Float64Array(0), c, 0.004);
  }
  /** The path a route has walked (points in units), drawn over the tree and path. */
  private trail: THREE.LineSegments | null = null;
  setTrail(points: [number, number][] | null) {
    const p = points ?? [];
    const edges = new Float64Array(4 * Math.max(0, p.length - 1));
    for (let k = 1; k < p.length; k++) edges.set([p[k - 1][0], p[k - 1][1], p[k][0], p[k][1]], 4 * (k - 1));
    const c = new Float32Array(3 * Math.max(0, p.length - 1)).fill(0.12);
    this.trail = this.replaceLines(this.trail, edges, c, 0.006);
  }
  /** A marker at the goal (units), or none. */
  setGoal(p: [number, number] | null) {
    this.dirty = true;
    if (this.goal) this.world.remove(this.goal);
    this.goal = null;
    if (!p) return;
    const u = this.unit;
    this.goal = new THREE.Mesh(new THREE.RingGeometry(0.35 * u, 0.55 * u, 32), new THREE.MeshBasicMaterial({ color: 0xd91a8c, side: THREE.DoubleSide }));
    this.goal.position.set(p[0] * u, p[1] * u, 0.003);
    this.world.add(this.goal);
  }
  private replaceLines(old: THREE.LineSegments | null, edges: Float64Array, colours: Float32Array, z: number) {
    this.dirty = true;
    if (old) {
      this.world.remove(old);
      old.geometry.dispose();
    }
    const u = this.unit;
    const pos: number[] = [];
    const col: number[] = [];
    for (let i = 0; i < edges.length / 4; i++) {
      const [x0, y0, x1, y1] = edges.subarray(4 * i, 4 * i + 4);
      const pieces = Math.max(1, Math.ceil(Math.hypot(x1 - x0, y1 - y0)));
      for (let k = 0; k < pieces; k++) {
        const a = k / pieces, b = (k + 1) / pieces;
        pos.push((x0 + (x1 - x0) * a) * u, (y0 + (y1 - y0) * a) * u, z, (x0 + (x1 - x0) * b) * u, (y0 + (y1 - y0) * b) * u, z);
        col.push(colours[3 * i], colours[3 * i + 1], colours[3 * i + 2], colours[3 * i], colours[3 * i + 1], colours[3 * i + 2]);
      }
    }
    const geo = new THREE.BufferGeometry();
    geo.setAttribute("position", new THREE.Float32BufferAttribute(pos, 3));
    geo.setAttribute("color", new THREE.Float32BufferAttribute(col, 3));
    const lines = new THREE.LineSegments(geo, new THREE.LineBasicMaterial({ vertexColors: true, toneMapped: false }));
    this.world.add(lines);
    return lines;
  }

  /** The point of the ground (units) under a point of the canvas (client coordinates). */
  groundPoint(clientX: number, clientY: number): [number, number] | null {
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    // The ground is z = 0 in the world group, y = 0 in three's frame.
    const hit = ray.ray.intersectPlane(new THREE.Plane(new THREE.Vector3(0, 1, 0), 0), new THREE.Vector3());
    if (!hit) return null;
    const local = this.world.worldToLocal(hit.clone());
    return [local.x / this.unit, local.y / this.unit];
  }

  /** Where a ground point (units) shows on the canvas (client coordinates). */
  groundScreenPoint(x: number, y: number): [number, number] {
    this.scene.updateMatrixWorld();
    const p = new THREE.Vector3(x * this.unit, y * this.unit, 0).applyMatrix4(this.world.matrixWorld).project(this.camera);
    const r = this.renderer.domElement.getBoundingClientRect();
    return [r.left + ((p.x + 1) / 2) * r.width, r.top + ((1 - p.y) / 2) * r.height];
  }

  /** The module under a point of the canvas (client coordinates), if any. */
  pick(clientX: number, clientY: number): number | null {
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const hit = ray.intersectObject(this.robot, true)[0];
    return hit ? (hit.object.userData.module as number) : null;
  }

  /** Where module `m` shows on the canvas (client coordinates), or null: the top of half A's
   * floor box, off the hinge barrel, or where another module hides that (a gait's pose can lift
   * one module over another), the first top face or centre of its four boxes that picks it. */
  screenPoint(m: number): [number, number] | null {
    const a = this.halves[2 * m];
    if (!a) return null;
    this.scene.updateMatrixWorld();
    const r = this.renderer.domElement.getBoundingClientRect();
    const onCanvas = (p: THREE.Vector3): [number, number] => {
      p.project(this.camera);
      return [r.left + ((p.x + 1) / 2) * r.width, r.top + ((1 - p.y) / 2) * r.height];
    };
    const first = onCanvas(new THREE.Vector3(-0.25 * this.unit, 0, 0.0).applyMatrix4(a.matrixWorld));
    if (this.pick(first[0], first[1]) === m) return first;
    for (const half of [a, this.halves[2 * m + 1]]) {
      for (const box of half?.children ?? []) {
        if (!(box instanceof THREE.Mesh) || !(box.geometry instanceof THREE.BoxGeometry)) continue;
        for (const up of [0.45, 0]) {
          const local = box.position.clone().setZ(box.position.z + up * box.geometry.parameters.depth);
          const at = onCanvas(local.applyMatrix4(half.matrixWorld));
          if (this.pick(at[0], at[1]) === m) return at;
        }
      }
    }
    return first;
  }

  /** Module `m`'s colour (hex), as drawn. */
  colour(m: number): number | null {
    return this.materials[m]?.color.getHex() ?? null;
  }

  /** The drawn robot's centre (mean of its halves) in units, on the floor. */
  centreUnits(): [number, number] {
    return [this.lastCentre.x / this.unit, this.lastCentre.y / this.unit];
  }

  /** The robot's centre in three's frame. */
  private centre(): THREE.Vector3 {
    return this.lastCentre.clone().applyMatrix4(this.world.matrixWorld);
  }

  /** Draw the scene if anything in it changed (poses, states, labels, the tree, the camera, the
   * size); returns whether it drew. */
  render(): boolean {
    // Modules leaving rise and fade for 1.5 s: every frame changes until then.
    if (this.leaving && this.lastPoses && performance.now() - this.leaving.start < 1600) this.setPoses(this.lastPoses);
    const target = this.centre();
    if (this.follow) {
      // Follow: keep the camera's offset from the robot, move both with it.
      const delta = target.clone().sub(this.controls.target);
      if (delta.lengthSq() > 0) {
        this.controls.target.add(delta);
        this.camera.position.add(delta);
        this.dirty = true;
      }
    }
    // Damping goes on after a drag: update() moves the camera (its "change" marks the frame).
    this.controls.update();
    if (!this.dirty) return false;
    this.dirty = false;
    if (this.grid) {
      // The grid follows the robot in whole blocks, so it looks endless and never shifts.
      const block = GRID_BLOCK * this.unit;
      this.grid.position.set(Math.round(this.lastCentre.x / block) * block, Math.round(this.lastCentre.y / block) * block, 0.001);
    }
    this.sun.position.copy(target).add(new THREE.Vector3(1.2, 2.5, 0.8));
    this.sun.target.position.copy(target);
    this.renderer.render(this.scene, this.camera);
    this.labelRenderer.render(this.scene, this.camera);
    this.frames++;
    return true;
  }

  /**
   * Keep the frame rate: called once a second with the measured rate, it steps the quality down
   * (fewer pixels, then no shadows) while frames are slow, and back up when there is headroom.
   * A software rasteriser (SwiftShader, no GPU) needs the low steps; a GPU keeps the top one.
   */
  adapt(fps: number) {
    const before = this.quality;
    if (fps < 45 && this.quality > 0) this.quality--;
    else if (fps > 58 && this.quality < QUALITY_STEPS.length - 1 && this.headroom++ > 5) this.quality++;
    if (this.quality !== before) {
      this.headroom = 0;
      this.applyQuality();
    }
  }
  private headroom = 0;

  /** Full quality from now on, however slow (`?quality=full`: screenshots, comparisons). */
  fullQuality() {
    this.quality = QUALITY_STEPS.length - 1;
    this.applyQuality();
  }

  private applyQuality() {
    const q = QUALITY_STEPS[this.quality];
    this.dirty = true;
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2) * q.pixels);
    if (this.renderer.shadowMap.enabled !== q.shadows) {
      this.renderer.shadowMap.enabled = q.shadows;
      // Materials compile with or without shadow code.
      this.scene.traverse((o) => {
        if (o instanceof THREE.Mesh) (o.material as THREE.Material).needsUpdate = true;
      });
    }
    this.resize();
  }

  private resize() {
    this.dirty = true;
    const w = this.host.clientWidth || 1;
    const h = this.host.clientHeight || 1;
    this.renderer.setSize(w, h, false);
    this.labelRenderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    // The robot stays framed as the view changes size, until the user moves the camera.
    if (this.autoFrame && !this.userMoved && this.lastPoses) {
      this.framePending = true;
      this.setPoses(this.lastPoses);
    }
  }
  private userMoved = false;

  get unitMetres() {
    return this.unit;
  }
}

/** Quality steps, lowest first: pixel-ratio factor and shadows. */
const QUALITY_STEPS = [
  { pixels: 0.5, shadows: false },
  { pixels: 0.75, shadows: true },
  { pixels: 1, shadows: true },
];

/** Units per grid segment; the grid is GRID_SPAN units wide. */
const GRID_BLOCK = 5;
const GRID_SPAN = 80;

/**
 * Grid lines one unit apart in the ground plane (z = 0), every 5th darker, as short segments
 * rather than lines across the whole grid: SwiftShader (headless Chromium) drops a line with an
 * end behind the camera, and GridHelper's lines all span the grid.
 */
function gridLines(unit: number): THREE.LineSegments {
  const h = (GRID_SPAN / 2) * unit;
  const pos: number[] = [];
  const col: number[] = [];
  const minor = new THREE.Color(0xa7afba);
  const major = new THREE.Color(0x6b7480);
  for (let i = -GRID_SPAN / 2; i <= GRID_SPAN / 2; i++) {
    const c = i % GRID_BLOCK === 0 ? major : minor;
    const k = i * unit;
    for (let s = -h; s < h - 1e-9; s += GRID_BLOCK * unit) {
      const e = s + GRID_BLOCK * unit;
      pos.push(s, k, 0, e, k, 0, k, s, 0, k, e, 0);
      for (let n = 0; n < 4; n++) col.push(c.r, c.g, c.b);
    }
  }
  const geo = new THREE.BufferGeometry();
  geo.setAttribute("position", new THREE.Float32BufferAttribute(pos, 3));
  geo.setAttribute("color", new THREE.Float32BufferAttribute(col, 3));
  return new THREE.LineSegments(geo, new THREE.LineBasicMaterial({ vertexColors: true, toneMapped: false }));
}

/** Whether WebGL here is a software rasteriser (SwiftShader, llvmpipe): no GPU to lean on. */
function softwareRendering(): boolean {
  try {
    const gl = document.createElement("canvas").getContext("webgl2");
    if (!gl) return true;
    const info = gl.getExtension("WEBGL_debug_renderer_info");
    const name = String(info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER));
    gl.getExtension("WEBGL_lose_context")?.loseContext();
    return /swiftshader|llvmpipe|software/i.test(name);
  } catch {
    return false;
  }
}
