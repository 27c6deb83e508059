// The planning tree seen from above (method §6.4): the 100 × 100-unit area as its 20 × 20
// coverage cells, shaded by how many vertices each holds (white: none), the tree's edges coloured
// by primitive, the root, the goal and the path to it. Drawn on a canvas; the same drawing
// exports as SVG (vector) and PNG. Hand-drawn rather than a plotting library's heatmap: the
// tree and path go over the cells in one picture, and the SVG must not carry inline styles
// (the page's CSP forbids them).

export const PRIMITIVE_COLOURS: Record<string, string> = {
  forward: "#2c7fb8",
  backward: "#7b3294",
  left: "#1a9850",
  right: "#e66101",
};

export interface TopViewData {
  /** [origin x, origin y, size, cells per side], units. */
  area: number[];
  /** Per vertex: x, y, parent (−1 root), primitive index (−1 root), iteration. */
  vertices: Float64Array;
  primitives: string[];
  path: number[] | null;
  goal: [number, number] | null;
}

/** Something to draw on: a canvas or an SVG document being written. */
interface Painter {
  rect(x: number, y: number, w: number, h: number, fill: string): void;
  line(x0: number, y0: number, x1: number, y1: number, stroke: string, width: number): void;
  circle(x: number, y: number, r: number, fill: string): void;
  text(x: number, y: number, s: string): void;
}

const PX = 400;
const MARGIN = 18;

function paint(d: TopViewData, p: Painter, px: number) {
  const [ox, oy, size, n] = d.area;
  const scale = px / size;
  // Area x to the right, y up.
  const X = (x: number) => MARGIN + (x - ox) * scale;
  const Y = (y: number) => MARGIN + px - (y - oy) * scale;
  const counts = new Array(n * n).fill(0);
  const nv = d.vertices.length / 5;
  for (let i = 0; i < nv; i++) {
    const cx = Math.floor(((d.vertices[5 * i] - ox) / size) * n);
    const cy = Math.floor(((d.vertices[5 * i + 1] - oy) / size) * n);
    if (cx >= 0 && cy >= 0 && cx < n && cy < n) counts[cy * n + cx]++;
  }
  const max = Math.max(1, ...counts);
  p.rect(MARGIN, MARGIN, px, px, "#ffffff");
  const cell = px / n;
  for (let cy = 0; cy < n; cy++)
    for (let cx = 0; cx < n; cx++) {
      const c = counts[cy * n + cx];
      if (c === 0) continue;
      // Light to dark blue-green with the log of the count.
      const t = Math.log(1 + c) / Math.log(1 + max);
      const r = Math.round(215 - 150 * t), g = Math.round(240 - 90 * t), b = Math.round(230 - 80 * t);
      p.rect(MARGIN + cx * cell, MARGIN + px - (cy + 1) * cell, cell, cell, `rgb(${r},${g},${b})`);
    }
  for (let i = 0; i <= n; i++) {
    p.line(MARGIN + i * cell, MARGIN, MARGIN + i * cell, MARGIN + px, "#e3e7ec", 1);
    p.line(MARGIN, MARGIN + i * cell, MARGIN + px, MARGIN + i * cell, "#e3e7ec", 1);
  }
  for (let i = 1; i < nv; i++) {
    const parent = d.vertices[5 * i + 2];
    const prim = d.primitives[d.vertices[5 * i + 3]] ?? "forward";
    p.line(X(d.vertices[5 * parent]), Y(d.vertices[5 * parent + 1]), X(d.vertices[5 * i]), Y(d.vertices[5 * i + 1]), PRIMITIVE_COLOURS[prim] ?? "#333", 1.2);
  }
  if (d.path)
    for (let k = 1; k < d.path.length; k++) {
      const a = d.path[k - 1], b = d.path[k];
      p.line(X(d.vertices[5 * a]), Y(d.vertices[5 * a + 1]), X(d.vertices[5 * b]), Y(d.vertices[5 * b + 1]), "#d91a8c", 3);
    }
  if (nv > 0) p.circle(X(d.vertices[0]), Y(d.vertices[1]), 4, "#111111");
  if (d.goal) p.circle(X(d.goal[0]), Y(d.goal[1]), 5, "#d91a8c");
  const visited = counts.filter((c) => c > 0).length;
  p.text(MARGIN, MARGIN - 5, `${nv} vertices · visited ${((100 * visited) / (n * n)).toFixed(2)} % of ${n * n} cells`);
}

export class TopView {
  readonly canvas: HTMLCanvasElement;
  data: TopViewData | null = null;

  constructor(host: HTMLElement, onGoal: (p: [number, number]) => void) {
    this.canvas = document.createElement("canvas");
    this.canvas.width = this.canvas.height = PX + 2 * MARGIN;
    this.canvas.setAttribute("aria-label", "top view of the planning tree");
    host.appendChild(this.canvas);
    this.canvas.addEventListener("click", (e) => {
      const pt = this.toArea(e.clientX, e.clientY);
      if (pt) onGoal(pt);
    });
  }

  /** The area point (units) under a point of the page (client coordinates). */
  toArea(clientX: number, clientY: number): [number, number] | null {
    if (!this.data) return null;
    const r = this.canvas.getBoundingClientRect();
    const k = this.canvas.width / r.width;
    const [ox, oy, size] = this.data.area;
    const x = ((clientX - r.left) * k - MARGIN) / PX;
    const y = 1 - ((clientY - r.top) * k - MARGIN) / PX;
    if (x < 0 || x > 1 || y < 0 || y > 1) return null;
    return [ox + x * size, oy + y * size];
  }

  /** Where an area point shows on the page (client coordinates). */
  toClient(x: number, y: number): [number, number] | null {
    if (!this.data) return null;
    const r = this.canvas.getBoundingClientRect();
    const k = r.width / this.canvas.width;
    const [ox, oy, size] = this.data.area;
    return [r.left + (MARGIN + ((x - ox) / size) * PX) * k, r.top + (MARGIN + PX - ((y - oy) / size) * PX) * k];
  }

  /** The type size the canvas was last drawn with, in its own pixels (tests read it). */
  fontPx = 12;

  draw(d: TopViewData) {
    this.data = d;
    const g = this.canvas.getContext("2d")!;
    g.clearRect(0, 0, this.canvas.width, this.canvas.height);
    // The canvas is shown scaled to its panel: its type is drawn so that it shows at 11 px or
    // more there (12 px of the canvas showed at 7–8 px in the panel).
    const shown = this.canvas.getBoundingClientRect().width;
    const fontPx = Math.max(12, Math.ceil(11 * (shown > 0 ? this.canvas.width / shown : 1)));
    this.fontPx = fontPx;
    paint(d, {
      rect: (x, y, w, h, fill) => {
        g.fillStyle = fill;
        g.fillRect(x, y, w, h);
      },
      line: (x0, y0, x1, y1, stroke, width) => {
        g.strokeStyle = stroke;
        g.lineWidth = width;
        g.beginPath();
        g.moveTo(x0, y0);
        g.lineTo(x1, y1);
        g.stroke();
      },
      circle: (x, y, r, fill) => {
        g.fillStyle = fill;
        g.beginPath();
        g.arc(x, y, r, 0, 2 * Math.PI);
        g.fill();
      },
      text: (x, y, s) => {
        g.fillStyle = "#222";
        g.font = `${fontPx}px sans-serif`;
        g.fillText(s, x, y);
      },
    }, PX);
  }

  /** The drawing as an SVG document. */
  svg(): string {
    const out: string[] = [];
    const f = (v: number) => v.toFixed(2);
    if (this.data)
      paint(this.data, {
        rect: (x, y, w, h, fill) => out.push(`<rect x="${f(x)}" y="${f(y)}" width="${f(w)}" height="${f(h)}" fill="${fill}"/>`),
        line: (x0, y0, x1, y1, stroke, width) => out.push(`<line x1="${f(x0)}" y1="${f(y0)}" x2="${f(x1)}" y2="${f(y1)}" stroke="${stroke}" stroke-width="${width}"/>`),
        circle: (x, y, r, fill) => out.push(`<circle cx="${f(x)}" cy="${f(y)}" r="${r}" fill="${fill}"/>`),
        text: (x, y, s) => out.push(`<text x="${f(x)}" y="${f(y)}" font-family="sans-serif" font-size="12" fill="#222">${s.replace(/&/g, "&amp;").replace(/</g, "&lt;")}</text>`),
      }, PX);
    const w = PX + 2 * MARGIN;
    return `<svg xmlns="http://www.w3.org/2000/svg" width="${w}" height="${w}" viewBox="0 0 ${w} ${w}">\n${out.join("\n")}\n</svg>\n`;
  }

  png(): Promise<Blob | null> {
    return new Promise((resolve) => this.canvas.toBlob(resolve, "image/png"));
  }
}
