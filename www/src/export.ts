// Exports of the uPlot line plots: PNG (the plot's canvas with its title and legend drawn in)
// and SVG (the same series written as vector paths over the same scales). uPlot draws on a
// canvas and has no SVG output; the SVG is written here from its data, scales and series.
import type uPlot from "uplot";
import { saveBlob } from "./download";

const esc = (s: string) => s.replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");

/** Legend entries: label, colour, dash. */
function legend(u: uPlot): { label: string; stroke: string; dash: number[] | undefined; width: number }[] {
  // uPlot keeps a series' stroke as a function of the plot and the series' index.
  return u.series.slice(1).map((s, i) => ({
    label: String(s.label ?? ""),
    stroke: String((typeof s.stroke === "function" ? s.stroke(u, i + 1) : s.stroke) ?? "#333"),
    dash: s.dash,
    width: s.width ?? 1,
  }));
}

/** Nice tick values over [min, max]. */
function ticks(min: number, max: number, n = 5): number[] {
  if (!(max > min)) return [min];
  const raw = (max - min) / n;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((k) => k * mag).find((k) => k >= raw) ?? raw;
  const out: number[] = [];
  for (let v = Math.ceil(min / step) * step; v <= max + step * 1e-9; v += step) out.push(Number(v.toFixed(10)));
  return out;
}

/** The plot as an SVG document. */
export function uplotSvg(u: uPlot, title: string, xLabel: string, yLabel: string): string {
  const W = 640, H = 320, L = 56, R = 14, T = 34, B = 70;
  const xs = u.data[0] as number[];
  const sx = u.scales.x, sy = u.scales[u.series[1]?.scale ?? "y"];
  const x0 = sx.min ?? Math.min(...xs), x1 = sx.max ?? Math.max(...xs);
  const ys = u.data.slice(1).flatMap((d) => (d as (number | null)[]).filter((v): v is number => v !== null && Number.isFinite(v)));
  const y0 = sy?.min ?? Math.min(...ys), y1 = sy?.max ?? Math.max(...ys);
  // A log scale (uPlot's distr 3) maps log10 of the values, with ticks at powers of ten.
  const log = sy?.distr === 3 && y0 > 0;
  const f = (v: number) => (log ? Math.log10(v) : v);
  const X = (v: number) => L + ((v - x0) / (x1 - x0 || 1)) * (W - L - R);
  const Y = (v: number) => T + (1 - (f(v) - f(y0)) / (f(y1) - f(y0) || 1)) * (H - T - B);
  const yTicks = log ? ticks(Math.ceil(Math.log10(y0)), Math.floor(Math.log10(y1)), 6).filter(Number.isInteger).map((e) => 10 ** e) : ticks(y0, y1);
  const out: string[] = [`<rect x="0" y="0" width="${W}" height="${H}" fill="#ffffff"/>`];
  out.push(`<text x="${W / 2}" y="20" text-anchor="middle" font-size="14">${esc(title)}</text>`);
  for (const v of yTicks) {
    out.push(`<line x1="${L}" x2="${W - R}" y1="${Y(v).toFixed(2)}" y2="${Y(v).toFixed(2)}" stroke="#e6e9ee"/>`);
    out.push(`<text x="${L - 6}" y="${(Y(v) + 4).toFixed(2)}" text-anchor="end" font-size="11">${log ? v.toExponential(0) : v}</text>`);
  }
  // Whole x (iterations) gets whole ticks only.
  const whole = xs.every(Number.isInteger);
  for (const v of ticks(x0, x1).filter((t) => !whole || Number.isInteger(t))) {
    out.push(`<line x1="${X(v).toFixed(2)}" x2="${X(v).toFixed(2)}" y1="${T}" y2="${H - B}" stroke="#f0f2f5"/>`);
    out.push(`<text x="${X(v).toFixed(2)}" y="${H - B + 15}" text-anchor="middle" font-size="11">${v}</text>`);
  }
  out.push(`<text x="${(L + W - R) / 2}" y="${H - B + 32}" text-anchor="middle" font-size="11">${esc(xLabel)}</text>`);
  out.push(`<text x="14" y="${(T + H - B) / 2}" text-anchor="middle" font-size="11" transform="rotate(-90 14 ${(T + H - B) / 2})">${esc(yLabel)}</text>`);
  out.push(`<clipPath id="plot-area"><rect x="${L}" y="${T}" width="${W - L - R}" height="${H - T - B}"/></clipPath>`);
  legend(u).forEach((s, i) => {
    const data = u.data[i + 1] as (number | null)[];
    let d = "";
    let pen = false;
    data.forEach((v, k) => {
      if (v === null || !Number.isFinite(v)) return void (pen = false);
      d += `${pen ? "L" : "M"}${X(xs[k]).toFixed(2)},${Y(v).toFixed(2)}`;
      pen = true;
    });
    const dash = s.dash ? ` stroke-dasharray="${s.dash.join(" ")}"` : "";
    out.push(`<path d="${d}" fill="none" stroke="${s.stroke}" stroke-width="${s.width}"${dash} clip-path="url(#plot-area)"/>`);
    const lx = L + (i % 4) * 145, ly = H - 22 + Math.floor(i / 4) * 14;
    out.push(`<line x1="${lx}" x2="${lx + 20}" y1="${ly - 4}" y2="${ly - 4}" stroke="${s.stroke}" stroke-width="${s.width}"${dash}/>`);
    out.push(`<text x="${lx + 26}" y="${ly}" font-size="11">${esc(s.label)}</text>`);
  });
  out.push(`<rect x="${L}" y="${T}" width="${W - L - R}" height="${H - T - B}" fill="none" stroke="#9aa3ad"/>`);
  return `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="sans-serif">\n${out.join("\n")}\n</svg>\n`;
}

/** The plot as a PNG: its canvas (axes and lines) under its title, with a legend below. */
export function uplotPng(u: uPlot, title: string): Promise<Blob | null> {
  const src = u.ctx.canvas;
  const entries = legend(u);
  const rows = Math.ceil(entries.length / 3);
  const c = document.createElement("canvas");
  c.width = src.width;
  c.height = src.height + 30 + rows * 18 + 8;
  const g = c.getContext("2d")!;
  g.fillStyle = "#ffffff";
  g.fillRect(0, 0, c.width, c.height);
  g.fillStyle = "#222";
  g.font = "14px sans-serif";
  g.textAlign = "center";
  g.fillText(title, c.width / 2, 20);
  g.drawImage(src, 0, 30);
  g.textAlign = "left";
  g.font = "12px sans-serif";
  entries.forEach((s, i) => {
    const x = 10 + (i % 3) * Math.floor(c.width / 3), y = src.height + 30 + Math.floor(i / 3) * 18 + 12;
    g.strokeStyle = s.stroke;
    g.lineWidth = s.width;
    g.setLineDash(s.dash ?? []);
    g.beginPath();
    g.moveTo(x, y - 4);
    g.lineTo(x + 22, y - 4);
    g.stroke();
    g.fillStyle = "#222";
    g.fillText(s.label, x + 28, y);
  });
  return new Promise((resolve) => c.toBlob(resolve, "image/png"));
}

export async function downloadUplot(u: uPlot, kind: "svg" | "png", name: string, title: string, xLabel: string, yLabel: string) {
  if (kind === "svg") saveBlob(new Blob([uplotSvg(u, title, xLabel, yLabel)], { type: "image/svg+xml" }), `${name}.svg`);
  else {
    const b = await uplotPng(u, title);
    if (b) saveBlob(b, `${name}.png`);
  }
}
