// Box plots of failure experiments (method §9): the healthy runs first, then per case the
// coverage keeping the broken modules and after detaching them side by side, the threshold as a
// line. Built as SVG with the DOM (createElementNS, attributes, textContent): plotting
// libraries that draw box plots (Observable Plot, Vega) style through an inline <style> or
// style attributes, which the app's Content-Security-Policy (style-src 'self') refuses.

import { saveBlob } from "./download";
export const NS = "http://www.w3.org/2000/svg";

export interface BoxGroup {
  label: string;
  /** Keeping the broken modules (the healthy runs for the healthy group). */
  before: number[];
  /** After detaching them. */
  after: number[];
}

/** The threshold as the files and the captions give it (65.25, 11.5), not rounded further. */
export const thresholdText = (t: number) => `threshold ${Number(t.toFixed(2))} %`;

/** An SVG element with these attributes (no inline styles: the page's CSP forbids them). */
export function el(name: string, attrs: Record<string, string | number>, text?: string): SVGElement {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text !== undefined) e.textContent = text;
  return e;
}

/** The box plot of `groups`; `fiveNumbers` is the core's (min, q1, median, q3, max of a
 * group's values: the CLI's plots draw the same numbers). */
export function boxPlot(title: string, groups: BoxGroup[], threshold: number, fiveNumbers: (v: Float64Array) => Float64Array): SVGSVGElement {
  const slot = 90;
  const left = 60;
  const top = 40;
  const h = 360;
  const width = Math.max(620, left + 20 + slot * groups.length);
  const height = top + h + 90;
  const svg = el("svg", { xmlns: NS, width, height, viewBox: `0 0 ${width} ${height}`, "font-family": "sans-serif", "font-size": 12 }) as SVGSVGElement;
  svg.append(el("rect", { x: 0, y: 0, width, height, fill: "#fff" }));
  svg.append(el("text", { x: width / 2, y: 22, "text-anchor": "middle", "font-size": 16 }, title));
  // Up to the next ten above the data and the threshold (as the CLI's plot): reduced budgets
  // cover little of the area.
  const highest = Math.max(threshold, ...groups.flatMap((g) => [...g.before, ...g.after]));
  const yMax = Math.min(100, Math.max(10, Math.floor(highest / 10) * 10 + 10));
  const y = (v: number) => top + h - (v / yMax) * h;
  const step = yMax <= 30 ? 5 : 10;
  for (let v = 0; v <= yMax; v += step) {
    svg.append(el("line", { x1: left, x2: width - 10, y1: y(v), y2: y(v), stroke: "#eee" }));
    svg.append(el("text", { x: left - 6, y: y(v) + 4, "text-anchor": "end" }, String(v)));
  }
  const axis = el("text", { x: 16, y: top + h / 2, "text-anchor": "middle", transform: `rotate(-90 16 ${top + h / 2})` }, "coverage (% of cells)");
  svg.append(axis);
  const box = (values: number[], cx: number, colour: string) => {
    if (!values.length) return;
    const [min, q1, med, q3, max] = fiveNumbers(Float64Array.from(values));
    const w = 18;
    svg.append(el("line", { x1: cx, x2: cx, y1: y(max), y2: y(q3), stroke: colour, "stroke-width": 2 }));
    svg.append(el("line", { x1: cx, x2: cx, y1: y(q1), y2: y(min), stroke: colour, "stroke-width": 2 }));
    for (const v of [min, max]) svg.append(el("line", { x1: cx - w / 4, x2: cx + w / 4, y1: y(v), y2: y(v), stroke: colour, "stroke-width": 2 }));
    svg.append(el("rect", { x: cx - w / 2, y: y(q3), width: w, height: Math.max(1, y(q1) - y(q3)), fill: "none", stroke: colour, "stroke-width": 2 }));
    svg.append(el("line", { x1: cx - w / 2, x2: cx + w / 2, y1: y(med), y2: y(med), stroke: colour, "stroke-width": 3 }));
  };
  groups.forEach((g, i) => {
    const cx = left + 20 + slot * i + slot / 2;
    const both = g.after.length > 0;
    box(g.before, both ? cx - 12 : cx, "#1f77b4");
    box(g.after, cx + 12, "#d62728");
    const label = el("text", { x: cx, y: top + h + 14, "text-anchor": "end", transform: `rotate(-35 ${cx} ${top + h + 14})` }, g.label);
    svg.append(label);
  });
  svg.append(el("line", { x1: left, x2: width - 10, y1: y(threshold), y2: y(threshold), stroke: "#2f9e5b", "stroke-width": 2, "stroke-dasharray": "6 4" }));
  svg.append(el("text", { x: width - 12, y: y(threshold) - 4, "text-anchor": "end", fill: "#2f9e5b" }, thresholdText(threshold)));
  // Legend.
  const ly = height - 14;
  svg.append(el("rect", { x: left, y: ly - 9, width: 12, height: 10, fill: "none", stroke: "#1f77b4", "stroke-width": 2 }));
  // Healthy runs alone (a --healthy-only file) have nothing broken to keep or detach.
  if (groups.length === 1) {
    svg.append(el("text", { x: left + 18, y: ly }, "healthy runs"));
    return svg;
  }
  svg.append(el("text", { x: left + 18, y: ly }, "keeping the broken modules (healthy: as is)"));
  svg.append(el("rect", { x: left + 300, y: ly - 9, width: 12, height: 10, fill: "none", stroke: "#d62728", "stroke-width": 2 }));
  svg.append(el("text", { x: left + 318, y: ly }, "after detaching them"));
  return svg;
}

/** The same box plot for a narrow page (a phone): one row per group, coverage across, drawn at
 * `width` px so its type is the page's own size, not a wide plot shrunk to a third. */
export function boxPlotRows(title: string, groups: BoxGroup[], threshold: number, fiveNumbers: (v: Float64Array) => Float64Array, width: number): SVGSVGElement {
  const left = 10;
  const right = 14;
  const top = 54;
  const rowH = 44;
  const height = top + rowH * groups.length + 64;
  const svg = el("svg", { xmlns: NS, width, height, viewBox: `0 0 ${width} ${height}`, "font-family": "sans-serif", "font-size": 12 }) as SVGSVGElement;
  svg.append(el("rect", { x: 0, y: 0, width, height, fill: "#fff" }));
  svg.append(el("text", { x: left, y: 18, "font-size": 14 }, title));
  svg.append(el("text", { x: left, y: 36 }, "coverage (% of cells)"));
  const highest = Math.max(threshold, ...groups.flatMap((g) => [...g.before, ...g.after]));
  const xMax = Math.min(100, Math.max(10, Math.floor(highest / 10) * 10 + 10));
  const x = (v: number) => left + (v / xMax) * (width - left - right);
  const bottom = top + rowH * groups.length;
  const step = xMax <= 30 ? 5 : xMax <= 60 ? 10 : 20;
  for (let v = 0; v <= xMax; v += step) {
    svg.append(el("line", { x1: x(v), x2: x(v), y1: top - 4, y2: bottom, stroke: "#eee" }));
    svg.append(el("text", { x: x(v), y: bottom + 14, "text-anchor": v === 0 ? "start" : v === xMax ? "end" : "middle" }, String(v)));
  }
  const box = (values: number[], cy: number, colour: string) => {
    if (!values.length) return;
    const [min, q1, med, q3, max] = fiveNumbers(Float64Array.from(values));
    const hh = 10;
    svg.append(el("line", { x1: x(min), x2: x(q1), y1: cy, y2: cy, stroke: colour, "stroke-width": 2 }));
    svg.append(el("line", { x1: x(q3), x2: x(max), y1: cy, y2: cy, stroke: colour, "stroke-width": 2 }));
    for (const v of [min, max]) svg.append(el("line", { x1: x(v), x2: x(v), y1: cy - hh / 4, y2: cy + hh / 4, stroke: colour, "stroke-width": 2 }));
    svg.append(el("rect", { x: x(q1), y: cy - hh / 2, width: Math.max(1, x(q3) - x(q1)), height: hh, fill: "none", stroke: colour, "stroke-width": 2 }));
    svg.append(el("line", { x1: x(med), x2: x(med), y1: cy - hh / 2, y2: cy + hh / 2, stroke: colour, "stroke-width": 3 }));
  };
  groups.forEach((g, i) => {
    const y0 = top + rowH * i;
    svg.append(el("text", { x: left, y: y0 + 10 }, g.label));
    const both = g.after.length > 0;
    box(g.before, both ? y0 + 22 : y0 + 27, "#1f77b4");
    box(g.after, y0 + 35, "#d62728");
  });
  svg.append(el("line", { x1: x(threshold), x2: x(threshold), y1: top - 4, y2: bottom, stroke: "#2f9e5b", "stroke-width": 2, "stroke-dasharray": "6 4" }));
  const t = x(threshold);
  svg.append(el("text", { x: t < width / 2 ? t + 4 : t - 4, y: top - 8, "text-anchor": t < width / 2 ? "start" : "end", fill: "#2f9e5b" }, thresholdText(threshold)));
  const ly = bottom + 36;
  svg.append(el("rect", { x: left, y: ly - 9, width: 12, height: 10, fill: "none", stroke: "#1f77b4", "stroke-width": 2 }));
  if (groups.length === 1) {
    svg.append(el("text", { x: left + 18, y: ly }, "healthy runs"));
    return svg;
  }
  svg.append(el("text", { x: left + 18, y: ly }, "keeping the broken modules (healthy: as is)"));
  svg.append(el("rect", { x: left, y: ly + 9, width: 12, height: 10, fill: "none", stroke: "#d62728", "stroke-width": 2 }));
  svg.append(el("text", { x: left + 18, y: ly + 18 }, "after detaching them"));
  return svg;
}

/** Download an SVG element as a file. */
export function downloadSvg(svg: SVGSVGElement, name: string) {
  saveBlob(new Blob([new XMLSerializer().serializeToString(svg)], { type: "image/svg+xml" }), name);
}

/** Download an SVG element drawn into a PNG at twice its size. */
export async function downloadPng(svg: SVGSVGElement, name: string) {
  const url = URL.createObjectURL(new Blob([new XMLSerializer().serializeToString(svg)], { type: "image/svg+xml" }));
  try {
    const img = new Image();
    img.src = url;
    await img.decode();
    const c = document.createElement("canvas");
    c.width = 2 * svg.width.baseVal.value;
    c.height = 2 * svg.height.baseVal.value;
    const ctx = c.getContext("2d")!;
    ctx.scale(2, 2);
    ctx.drawImage(img, 0, 0);
    const blob = await new Promise<Blob | null>((r) => c.toBlob(r, "image/png"));
    if (blob) saveBlob(blob, name);
  } finally {
    URL.revokeObjectURL(url);
  }
}

