// The recovery timeline (A5, method §8): one bar per plan, its coverage against the threshold
// (dashed), re-learning rounds and the detaching between them, the step under way greyed. An
// SVG built element by element (attributes only: the page's CSP forbids inline styles), so
// it exports as it is (SVG) or rasterised (PNG).
import type { RecoveryStep } from "./recover";
import { el, NS } from "./boxplot";


export interface TimelineData {
  steps: RecoveryStep[];
  threshold: number | null;
  healthy: number[];
  /** What runs now ("planning", "re-learning", ...), or null when done. */
  running: string | null;
}

/** Width of one step's column, px: its label and value read at 11 px. */
const COLUMN = 52;

export function timeline(d: TimelineData): SVGSVGElement {
  const cols: { kind: string; label: string; value?: number; detached?: boolean }[] = [];
  for (const h of d.healthy) cols.push({ kind: "healthy", label: "healthy", value: h });
  for (const s of d.steps) {
    if (s.step === "plan") cols.push({ kind: "plan", label: s.round === 0 ? (s.detached ? "detached" : "broken") : `r${s.round}`, value: s.coverage_percent, detached: s.detached });
    else if (s.step === "relearn") cols.push({ kind: "relearn", label: `learn ${s.round}` });
    else cols.push({ kind: "detach", label: `${s.modules_before}→${s.modules_after}` });
  }
  if (d.running) cols.push({ kind: "running", label: d.running });
  // Drawn at its own size (text at 11 px or more), as wide as its steps need: the panel scrolls
  // a long recovery sideways rather than shrinking its text.
  const H = 236, L = 40, R = 10, T = 26, B = 62;
  const W = L + R + COLUMN * Math.max(cols.length, 7);
  const values = cols.flatMap((c) => (c.value !== undefined ? [c.value] : [])).concat(d.threshold ?? []);
  const top = Math.min(100, Math.max(5, ...values) * 1.15);
  const svg = el("svg", { xmlns: NS, width: W, height: H, viewBox: `0 0 ${W} ${H}`, role: "img", "aria-label": "recovery timeline" }) as SVGSVGElement;
  svg.append(el("rect", { x: 0, y: 0, width: W, height: H, fill: "#ffffff" }));
  const y = (v: number) => T + (H - T - B) * (1 - v / top);
  for (let k = 0; k <= 4; k++) {
    const v = (top * k) / 4;
    svg.append(el("line", { x1: L, x2: W - R, y1: y(v), y2: y(v), stroke: "#e3e7ec" }));
    svg.append(el("text", { x: L - 4, y: y(v) + 4, "text-anchor": "end", "font-size": 11, "font-family": "sans-serif", fill: "#555" }, v.toFixed(0)));
  }
  svg.append(el("text", { x: 4, y: 14, "font-size": 12, "font-family": "sans-serif", fill: "#222" }, "coverage % per plan"));
  const w = COLUMN;
  cols.forEach((c, i) => {
    const x = L + i * w;
    if (c.value !== undefined) {
      const fill = c.kind === "healthy" ? "#9aa3ad" : c.detached ? "#1a9850" : "#3d7bd9";
      svg.append(el("rect", { x: x + w * 0.15, y: y(c.value), width: w * 0.7, height: y(0) - y(c.value), fill }));
      svg.append(el("text", { x: x + w / 2, y: y(c.value) - 3, "text-anchor": "middle", "font-size": 11, "font-family": "sans-serif", fill: "#222" }, c.value.toFixed(1)));
    } else if (c.kind === "relearn") {
      svg.append(el("text", { x: x + w / 2, y: y(0) - 6, "text-anchor": "middle", "font-size": 16, "font-family": "sans-serif", fill: "#7b3294" }, "↻"));
    } else if (c.kind === "detach") {
      svg.append(el("line", { x1: x + w / 2, x2: x + w / 2, y1: T, y2: y(0), stroke: "#e66101", "stroke-width": 2 }));
      svg.append(el("text", { x: x + w / 2, y: T - 4, "text-anchor": "middle", "font-size": 11, "font-family": "sans-serif", fill: "#e66101" }, "detach"));
    } else {
      svg.append(el("rect", { x: x + w * 0.15, y: T, width: w * 0.7, height: y(0) - T, fill: "#eef1f5", stroke: "#c5ccd5", "stroke-dasharray": "3 3" }));
    }
    svg.append(el("text", { x: x + w / 2, y: H - B + 14, "text-anchor": "middle", "font-size": 11, "font-family": "sans-serif", fill: "#333" }, c.label));
  });
  if (d.threshold !== null) {
    svg.append(el("line", { x1: L, x2: W - R, y1: y(d.threshold), y2: y(d.threshold), stroke: "#d9453d", "stroke-dasharray": "5 4", "stroke-width": 1.5 }));
    svg.append(el("text", { x: W - R, y: y(d.threshold) - 4, "text-anchor": "end", "font-size": 11, "font-family": "sans-serif", fill: "#d9453d" }, `threshold ${d.threshold.toFixed(2)} %`));
  }
  svg.append(el("line", { x1: L, x2: W - R, y1: y(0), y2: y(0), stroke: "#333" }));
  svg.append(el("text", { x: 4, y: H - 24, "font-size": 11, "font-family": "sans-serif", fill: "#555" }, "grey: healthy plans · blue: broken robot"));
  svg.append(el("text", { x: 4, y: H - 8, "font-size": 11, "font-family": "sans-serif", fill: "#555" }, "green: after detaching · ↻ re-learning"));
  return svg;
}
