// The route study on results.html (method §11.5): `cosmo route-summary --out`'s file, every
// route of the study with its settings. Its caption, plot and table are made from the file, so
// they cannot say something the file does not.

import crossUrl from "../../docs/results/route/study-cross.json?url";
import dogUrl from "../../docs/results/route/study-dog.json?url";
import type { Finding } from "./findings";
import { el, NS } from "./boxplot";

/** The shipped route studies, each a tab after the failure experiments'. */
export const ROUTE_FINDINGS: (Finding & { file: string })[] = [
  {
    name: "cross on the move",
    file: "study-cross.json",
    url: crossUrl,
    lead: "The cross on its way to a goal 30 units off, a module breaking on the way, which nothing tells it: does naming the failure from its servos and planning on with gaits for its broken self get it there more often than carrying on?",
  },
  {
    name: "dog on the move",
    file: "study-dog.json",
    url: dogUrl,
    lead: "The dog on its way to a goal 30 units off, a module breaking on the way: the same question on four legs.",
  },
];

type Mode = "healthy" | "recover" | "carry_on";
export interface RouteResult {
  case: { index: number; mode: Mode; goal: [number, number]; failure: string; fail_at_s: number; world: { friction: number; servo_gain: number; noise_rad: number }; seed: number };
  reached: boolean;
  not_reached: { reason: string } | null;
  time_s: number;
  distance: number;
  legs: number;
  replans: number;
  detections: { detection: { module: number; kind: string; time_s: number }; correct: boolean; delay_s: number | null }[];
}
export interface RouteStudyFile {
  robot: string;
  study: { seed: number; goals: [number, number][]; fail_at_s: [number, number]; iterations: number; expansions: number; seconds: number; params: { dt_s: number; solver_iterations: number; pgs_iterations: number } };
  relearn: [number, number] | null;
  library: string[];
  results: RouteResult[];
  goals: { goal: [number, number]; modes: { mode: Mode; routes: number; reached: number; median_time_s: number }[]; only_recovering: string[]; only_carrying_on: string[] }[];
}

const MODE_WORDS: Record<Mode, string> = { healthy: "healthy", recover: "recovering on the move", carry_on: "carrying on" };
const n = (k: number, one: string, many: string) => `${k} ${k === 1 ? one : many}`;

/** What the study's file says, in sentences: what was run, and per goal how each mode came out. */
export function routeCaption(m: RouteStudyFile): string[] {
  const s = m.study;
  const p = s.params;
  const failures = new Set(m.results.filter((r) => r.case.mode === "recover").map((r) => r.case.failure)).size;
  const gaits = m.library.length
    ? `gaits from a library of ${n(m.library.length, "failure", "failures")}${m.relearn ? `, else re-learned (${m.relearn[0]} × ${m.relearn[1]})` : ""}`
    : m.relearn
      ? `gaits re-learned on the move (${m.relearn[0]} × ${m.relearn[1]})`
      : "its healthy gaits for the broken model";
  const lines = [
    `${n(m.results.length, "route", "routes")} of the ${m.robot}: for each of ${n(failures, "single failure", "single failures")}, one route recovering on the move (the detector on, ${gaits}) and one carrying on (no detector, re-planning on drift only), in the same seeded world, the failure at a seeded time (${s.fail_at_s[0]}–${s.fail_at_s[1]} s); a healthy route per goal. Plans of ${s.iterations} iterations, at most ${s.expansions} expansions of ${s.seconds} s primitives, at the converged physics (steps of 1/${Math.round(1 / p.dt_s)} s, ${p.solver_iterations} solver iterations × ${p.pgs_iterations} passes).`,
  ];
  for (const g of m.goals) {
    const cell = (mode: Mode) => {
      const x = g.modes.find((y) => y.mode === mode)!;
      return `${MODE_WORDS[mode]} ${x.reached} of ${x.routes}${x.reached ? ` (median ${Math.round(x.median_time_s)} s)` : ""}`;
    };
    const only = (v: string[], who: string) => (v.length ? ` Only ${who} reached it with ${v.join(", ")}.` : "");
    lines.push(`To (${g.goal[0]}, ${g.goal[1]}): ${cell("healthy")}, ${cell("recover")}, ${cell("carry_on")} reached the goal.${only(g.only_recovering, "recovering")}${only(g.only_carrying_on, "carrying on")}`);
  }
  return lines;
}


/** Per goal a panel (as `cosmo route-summary --svg`): each failure's recovering (blue) and
 * carrying-on (red) walk time to the goal, × at the top where it did not get there, the healthy
 * route's time as a green line. `width`: the page's; the failures' columns narrow to it. */
export function routePlot(m: RouteStudyFile, width = 0): SVGSVGElement {
  const failures = [...new Set(m.results.filter((r) => r.case.mode === "recover").map((r) => r.case.failure))];
  const left = 56;
  const slot = Math.max(18, Math.min(34, ((width || 900) - left - 20) / Math.max(1, failures.length)));
  const w = left + 20 + slot * failures.length;
  // The legend's items in a row where they fit, else one per line.
  const perRow = w >= 640 ? 4 : 1;
  const legendH = 18 * Math.ceil(4 / perRow);
  const plotH = 200;
  const panel = 30 + legendH + plotH + 50;
  const height = panel * m.goals.length;
  const svg = el("svg", { xmlns: NS, width: w, height, viewBox: `0 0 ${w} ${height}`, "font-family": "sans-serif", "font-size": 12 }) as SVGSVGElement;
  svg.append(el("rect", { x: 0, y: 0, width: w, height, fill: "#fff" }));
  const top = Math.max(...m.results.map((r) => r.time_s));
  const yMax = Math.ceil(top / 50) * 50 + 50;
  const colour: Record<Mode, string> = { healthy: "#2ca02c", recover: "#1f77b4", carry_on: "#d62728" };
  const cross = (cx: number, cy: number, c: string) => el("path", { d: `M${cx - 4},${cy - 4}L${cx + 4},${cy + 4}M${cx - 4},${cy + 4}L${cx + 4},${cy - 4}`, stroke: c, "stroke-width": 2 });
  m.goals.forEach((g, k) => {
    const p0 = k * panel;
    svg.append(el("text", { x: w / 2, y: p0 + 20, "text-anchor": "middle", "font-size": 14 }, `${m.robot}: walk time to (${g.goal[0]}, ${g.goal[1]}), a failure on the way`));
    const here = m.results.filter((r) => r.case.goal[0] === g.goal[0] && r.case.goal[1] === g.goal[1]);
    const healthy = here.find((r) => r.case.mode === "healthy");
    const items: [string, SVGElement][] = [
      [MODE_WORDS.recover, el("circle", { cx: 6, cy: 0, r: 4, fill: colour.recover })],
      [MODE_WORDS.carry_on, el("circle", { cx: 6, cy: 0, r: 4, fill: colour.carry_on })],
      [`healthy${healthy?.reached ? ` (${healthy.time_s.toFixed(0)} s)` : ": not reached"}`, el("line", { x1: 0, x2: 12, y1: 0, y2: 0, stroke: colour.healthy, "stroke-width": 2 })],
      ["not reached", cross(6, 0, "#555")],
    ];
    items.forEach(([label, mark], j) => {
      const lx = left + (j % perRow) * 150;
      const ly = p0 + 36 + 18 * Math.floor(j / perRow);
      const item = el("g", { transform: `translate(${lx} ${ly})` });
      item.append(mark, el("text", { x: 18, y: 4 }, label));
      svg.append(item);
    });
    const y0 = p0 + 30 + legendH;
    const y = (v: number) => y0 + plotH - (v / yMax) * plotH;
    const x = (i: number, off: number) => left + slot * (i + 0.5 + off);
    for (let v = 0; v <= yMax; v += yMax > 300 ? 100 : 50) {
      svg.append(el("line", { x1: left, x2: w - 10, y1: y(v), y2: y(v), stroke: "#eee" }));
      svg.append(el("text", { x: left - 6, y: y(v) + 4, "text-anchor": "end" }, String(v)));
    }
    svg.append(el("text", { x: 14, y: y0 + plotH / 2, "text-anchor": "middle", transform: `rotate(-90 14 ${y0 + plotH / 2})` }, "walk time (s)"));
    if (healthy?.reached) {
      svg.append(el("line", { x1: left, x2: w - 10, y1: y(healthy.time_s), y2: y(healthy.time_s), stroke: colour.healthy, "stroke-width": 2 }));
    }
    failures.forEach((f, i) => {
      svg.append(el("text", { x: x(i, 0), y: y0 + plotH + 14, "text-anchor": "end", transform: `rotate(-45 ${x(i, 0)} ${y0 + plotH + 14})` }, f));
    });
    for (const r of here) {
      if (r.case.mode === "healthy") continue;
      const cx = x(failures.indexOf(r.case.failure), r.case.mode === "recover" ? -0.15 : 0.15);
      const c = colour[r.case.mode];
      const mark = r.reached ? el("circle", { cx, cy: y(r.time_s), r: 4, fill: c, class: "reached" }) : cross(cx, y(yMax) + 8, c);
      if (!r.reached) mark.setAttribute("class", "not-reached");
      mark.append(el("title", {}, `${r.case.failure}, ${MODE_WORDS[r.case.mode]}: ${r.reached ? `reached in ${r.time_s.toFixed(0)} s` : `not reached (${r.not_reached?.reason.replace(/_/g, " ") ?? "?"})`}`));
      svg.append(mark);
    }
  });
  return svg;
}

/** The table's header and rows: one per route. */
export function routeRows(m: RouteStudyFile): string[][] {
  return [
    ["goal", "failure", "mode", "breaks at s", "world (friction, servo gain, noise rad)", "reached", "walk s", "legs", "re-plans", "detected"],
    ...m.results.map((r) => {
      const c = r.case;
      const d = r.detections[0];
      return [
        `${c.goal[0]},${c.goal[1]}`,
        c.failure || "none",
        MODE_WORDS[c.mode],
        c.failure ? c.fail_at_s.toFixed(1) : "",
        `${c.world.friction.toFixed(2)}, ${c.world.servo_gain.toFixed(2)}, ${c.world.noise_rad.toFixed(3)}`,
        r.reached ? "yes" : `no: ${r.not_reached?.reason.replace(/_/g, " ") ?? ""}`,
        r.time_s.toFixed(0),
        String(r.legs),
        String(r.replans),
        d ? `${d.detection.module}:${d.detection.kind} at ${d.detection.time_s.toFixed(1)} s${d.delay_s != null ? ` (${d.delay_s.toFixed(1)} s after)` : d.correct ? "" : " (wrong)"}` : "",
      ];
    }),
  ];
}

/** The rows as CSV (what the page's CSV button saves on this tab). */
export function routeCsv(m: RouteStudyFile): string {
  const q = (s: string) => (/[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s);
  return routeRows(m).map((r) => r.map(q).join(",")).join("\n") + "\n";
}
