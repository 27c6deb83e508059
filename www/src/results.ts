// The results viewer: a results file made by the CLI (`cosmo experiment --out`, or merged
// shards from a cluster) loads here and plots as method §9 box plots, with its table; the plot
// exports as SVG and PNG and the results as the CLI's CSV. The core checks the file.
// Experiments also run here (shipped or uploaded files), in a pool of workers, plotted as their
// runs finish, kept in IndexedDB as they go and resumed after a reload.
// The full build: results, experiments (the page opens on them, so it loads it at once).
import init, { fiveNumbers, resultsCsv, resultsDigested } from "../pkg-full/cosmo.js";
import { boxPlot, boxPlotRows, downloadPng, downloadSvg, thresholdText, type BoxGroup } from "./boxplot";
import { saveBlob } from "./download";
import { WorkerPool } from "./pool";
import { activeExperiment, forgetActive, runExperiment, type ExperimentOverrides } from "./experiment";
import { loadFullCore } from "./plan";
import { caption, FINDINGS, type Finding, type ResultsSummary } from "./findings";
import { ROUTE_FINDINGS, routeCaption, routeCsv, routePlot, routeRows, type RouteStudyFile } from "./route-findings";

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
interface Run { run: number; seed: number; initial_percent: number; before_detaching_percent: number; after_detaching_percent: number | null; outcome: string; modules_after_detaching: number | null }
interface Results {
  experiment: { name: string; runs: number };
  robot: string;
  threshold_percent: number;
  healthy: { run: number; coverage_percent: number }[];
  cases: { name: string; failures: string; runs: Run[] }[];
  shard: { index: number; count: number } | null;
}

let svg: SVGSVGElement | null = null;
/** Draw the shown results' plot for the page's width now (again when the width changes). */
let drawPlot: (() => void) | null = null;
/** Below this width the plot is drawn as rows: the wide plot scaled to it would have 4 px type. */
const NARROW_PX = 600;
let lastPlotWidth = 0;
new ResizeObserver(() => {
  const w = document.getElementById("plot")?.clientWidth ?? 0;
  if ((w < NARROW_PX) !== (lastPlotWidth < NARROW_PX) || (w < NARROW_PX && w !== lastPlotWidth)) drawPlot?.();
  lastPlotWidth = w;
}).observe(document.getElementById("plot")!);
let csv = "";
let name = "results";
const ready = init();

/** Show a results file: its plot, table and caption (`lead` first: where it comes from).
 * `partial`: a run's results so far, shown while they read as a whole (the healthy runs all in,
 * each case's runs complete) and passed over, not reported, while they do not. */
async function show(text: string, file: string, lead = `${file}:`, finding: string | null = null, partial = false) {
  await ready;
  if (!partial) $("error").textContent = "";
  if (isRouteStudy(text)) return showRoute(text, file, lead, finding);
  let digested = true;
  try {
    csv = resultsCsv(text, file); // the core's check: a file that is not results says where
    digested = resultsDigested(text, file); // a unit edited by hand fails the check above
  } catch (e) {
    if (!partial) $("error").textContent = e instanceof Error ? e.message : String(e);
    return;
  }
  const r = JSON.parse(text) as Results;
  name = file.replace(/\.json$/, "");
  showCaption([lead, ...caption(r as unknown as ResultsSummary)], finding);
  coverageWords(true);
  const groups: BoxGroup[] = [
    { label: "healthy", before: r.healthy.map((h) => h.coverage_percent), after: [] },
    ...r.cases.map((c) => ({
      label: c.name,
      before: c.runs.map((x) => x.before_detaching_percent),
      after: c.runs.flatMap((x) => (x.after_detaching_percent == null ? [] : [x.after_detaching_percent])),
    })),
  ];
  const shard = r.shard ? ` (shard ${r.shard.index}/${r.shard.count})` : "";
  const title = `${r.experiment.name}: ${r.experiment.runs} runs per case${shard}`;
  // The downloads are the wide plot; a narrow page shows it as rows (readable type).
  svg = boxPlot(title, groups, r.threshold_percent, fiveNumbers);
  drawPlot = () => {
    const host = $("plot");
    const w = host.clientWidth;
    host.replaceChildren(w > 0 && w < NARROW_PX ? boxPlotRows(title, groups, r.threshold_percent, fiveNumbers, w) : svg!);
  };
  drawPlot();
  $("table").replaceChildren(
    row(["case", "failures", "run", "initial %", "keeping %", "after detaching %", "modules after", "outcome"], "th"),
    // The healthy runs first, as the CSV has them: their coverage is the plan's (initial).
    ...r.healthy.map((h) => row(["healthy", "", String(h.run), h.coverage_percent.toFixed(1), "", "", "", ""])),
    ...r.cases.flatMap((c) =>
      c.runs.map((x) =>
        row([c.name, c.failures, String(x.run), x.initial_percent.toFixed(1), x.before_detaching_percent.toFixed(1), x.after_detaching_percent?.toFixed(1) ?? "", String(x.modules_after_detaching ?? ""), x.outcome.replace(/_/g, " ")]),
      ),
    ),
  );
  for (const id of ["svg", "png", "csv"]) ($(id) as HTMLButtonElement).disabled = false;
  $("status").textContent = `${r.robot}: ${r.cases.length} cases, ${r.cases.reduce((a, c) => a + c.runs.length, 0)} runs, ${thresholdText(r.threshold_percent)}${digested ? "" : " (an older file: this page cannot tell whether its numbers were edited by hand)"}`;
}

/** A table row of text cells (text from a file, never HTML). */
function row(cells: string[], tag = "td") {
  const tr = document.createElement("tr");
  for (const c of cells) {
    const td = document.createElement(tag);
    td.textContent = c;
    tr.append(td);
  }
  return tr;
}

/** The caption's lines, and which tab is selected (none for a loaded file). */
function showCaption(lines: string[], finding: string | null) {
  $("caption").replaceChildren(...lines.map((t) => Object.assign(document.createElement("p"), { textContent: t })));
  for (const tab of document.querySelectorAll<HTMLButtonElement>("#finding-tabs [role=tab]")) {
    const on = tab.dataset.finding === finding;
    tab.setAttribute("aria-selected", String(on));
    tab.classList.toggle("active", on);
  }
}

/** Show the words on coverage and the box plots with an experiment's results, not with a route
 * study's (whose plot is times to the goal). */
function coverageWords(shown: boolean) {
  $("box-hint").hidden = !shown;
  $("coverage-def").hidden = !shown;
}

/** Whether a file is a route study's (`cosmo route-summary --out`) rather than an experiment's. */
function isRouteStudy(text: string): boolean {
  try {
    const v = JSON.parse(text) as Record<string, unknown>;
    return v !== null && typeof v === "object" && "goals" in v && "results" in v && "study" in v && !("experiment" in v);
  } catch {
    return false;
  }
}

/** Show a route study: its caption, the times to the goal per failure and mode, its routes. */
function showRoute(text: string, file: string, lead: string, finding: string | null) {
  let m: RouteStudyFile;
  let rows: string[][];
  try {
    m = JSON.parse(text) as RouteStudyFile;
    rows = routeRows(m);
    showCaption([lead, ...routeCaption(m)], finding);
    coverageWords(false);
  } catch (e) {
    $("error").textContent = `${file}: not a whole route study (${e instanceof Error ? e.message : String(e)}); make it with cosmo route-summary --out`;
    return;
  }
  name = file.replace(/\.json$/, "");
  csv = routeCsv(m);
  svg = routePlot(m);
  drawPlot = () => {
    const w = $("plot").clientWidth;
    $("plot").replaceChildren(w > 0 && w < NARROW_PX ? routePlot(m, w) : svg!);
  };
  drawPlot();
  $("table").replaceChildren(row(rows[0], "th"), ...rows.slice(1).map((r) => row(r)));
  for (const id of ["svg", "png", "csv"]) ($(id) as HTMLButtonElement).disabled = false;
  $("status").textContent = `${m.robot}: ${m.results.length} routes to ${m.goals.length} goals`;
}

// The shipped findings, one tab each; the first shows on load, before anything is run.
/** Counts what was asked to show: a finding still loading when a file is loaded stays unshown. */
let asked = 0;
const ALL_FINDINGS: (Finding & { file?: string })[] = [...FINDINGS, ...ROUTE_FINDINGS];
async function showFinding(i: number) {
  const f = ALL_FINDINGS[i];
  const me = ++asked;
  try {
    const res = await fetch(f.url);
    if (!res.ok) throw new Error(`${res.status} ${res.statusText}`);
    const text = await res.text();
    if (me === asked) await show(text, f.file ?? `${f.name}.json`, f.lead, f.name);
  } catch (e) {
    $("error").textContent = `the shipped ${f.name} findings did not load (${e instanceof Error ? e.message : String(e)})`;
  }
}
const tabs = ALL_FINDINGS.map((f, i) => {
  const b = document.createElement("button");
  b.setAttribute("role", "tab");
  b.dataset.finding = f.name;
  b.setAttribute("aria-controls", "caption");
  b.textContent = f.name;
  b.addEventListener("click", () => void showFinding(i));
  return b;
});
$("finding-tabs").replaceChildren(...tabs);
$("finding-tabs").addEventListener("keydown", (e) => {
  const i = tabs.indexOf(document.activeElement as HTMLButtonElement);
  const k = (e as KeyboardEvent).key;
  const j = k === "ArrowRight" ? (i + 1) % tabs.length : k === "ArrowLeft" ? (i + tabs.length - 1) % tabs.length : -1;
  if (i < 0 || j < 0) return;
  e.preventDefault();
  tabs[j].focus();
  void showFinding(j);
});
void showFinding(0);

$<HTMLInputElement>("load").addEventListener("change", async (e) => {
  const f = (e.target as HTMLInputElement).files?.[0];
  asked++;
  if (f) await show(await f.text(), f.name);
});
window.addEventListener("dragover", (e) => e.preventDefault());
window.addEventListener("drop", async (e) => {
  e.preventDefault();
  const f = e.dataTransfer?.files[0];
  asked++;
  if (f) await show(await f.text(), f.name);
});
$("svg").addEventListener("click", () => svg && downloadSvg(svg, `${name}.svg`));
$("png").addEventListener("click", () => svg && void downloadPng(svg, `${name}.png`));
$("csv").addEventListener("click", () => saveBlob(new Blob([csv], { type: "text/csv" }), `${name}.csv`));

// Running experiments.
const pool = new WorkerPool(WorkerPool.defaultSize(), () => new Worker(new URL("./eval-worker.ts", import.meta.url), { type: "module" }));
let expText = "";
let expFile = "";
let expRobot = "";
let running: AbortController | null = null;
let lastResults: string | null = null;
let progress = { done: 0, units: 0, restored: 0, finished: false };
const BUDGET: [string, string][] = [
  ["exp-runs", "runs"],
  ["exp-plan", "planIterations"],
  ["exp-expansions", "maxExpansions"],
  ["exp-seconds", "primitiveSeconds"],
  ["exp-learn", "learnIterations"],
  ["exp-particles", "particles"],
  ["exp-rounds", "rounds"],
];

/** Read an experiment file into the form (its budget as the starting values); errors say where. */
async function useExperiment(text: string, file: string) {
  $("exp-error").textContent = "";
  const { ExperimentRunner } = await loadFullCore();
  try {
    const r = new ExperimentRunner(text, file, {}, expRobot);
    const info = r.info() as { runs: number; budget: Record<string, number>; units: number; cases: unknown[]; robot: string };
    r.free();
    const b = info.budget;
    const values: Record<string, number> = { runs: info.runs, planIterations: b.plan_iterations, maxExpansions: b.max_expansions, primitiveSeconds: b.primitive_seconds, learnIterations: b.learn_iterations, particles: b.particles, rounds: b.rounds };
    for (const [id, k] of BUDGET) $<HTMLInputElement>(id).value = String(values[k]);
    expText = text;
    expFile = file;
    $("exp-status").textContent = `${file}: ${info.robot}, ${info.cases.length} cases, ${info.units} work units at the file's budget`;
    ($("exp-run") as HTMLButtonElement).disabled = false;
  } catch (e) {
    $("exp-error").textContent = e instanceof Error ? e.message : String(e);
    ($("exp-run") as HTMLButtonElement).disabled = expText === "";
  }
}

function overrides(): ExperimentOverrides {
  const o: Record<string, number> = {};
  for (const [id, k] of BUDGET) {
    const v = $<HTMLInputElement>(id).value.trim();
    if (v !== "") o[k] = Number(v);
  }
  return o as ExperimentOverrides;
}

async function run(text: string, file: string, o: ExperimentOverrides, robotText: string) {
  if (running) return;
  running = new AbortController();
  ($("exp-run") as HTMLButtonElement).disabled = true;
  ($("exp-stop") as HTMLButtonElement).disabled = false;
  const started = performance.now();
  const status = $("exp-status");
  const bar = $<HTMLProgressElement>("exp-progress");
  progress = { done: 0, units: 0, restored: 0, finished: false };
  try {
    const results = await runExperiment(text, file, o, robotText, pool, (p) => {
      progress = { done: p.done, units: p.units, restored: p.restored, finished: false };
      bar.value = p.done / p.units;
      const secs = (performance.now() - started) / 1000;
      status.textContent = `${p.done}/${p.units} units${p.restored ? ` (${p.restored} resumed from this browser)` : ""} · ${p.label}: ${p.phase} · ${secs.toFixed(0)} s`;
      asked++;
      if (p.phase === "done" || p.restored === p.done) void show(p.results, file.replace(/\.experiment$/, "") + "-results.json", "Run here:", null, true);
      if (actAt && p.phase === "done" && p.done >= actAt.k) {
        const a = actAt;
        actAt = null;
        if (a.act === "stop") stop();
        else {
          // What the run had when the page went (the test reads it after the reload).
          sessionStorage.setItem("cosmo-results-before-reload", JSON.stringify(progress));
          location.reload();
        }
      }
    }, running.signal);
    lastResults = results;
    progress.finished = true;
    bar.value = 1;
    await show(results, file.replace(/\.experiment$/, "") + "-results.json", "Run here:");
    status.textContent = `done: ${progress.units} units in ${((performance.now() - started) / 1000).toFixed(1)} s${progress.restored ? ` (${progress.restored} resumed)` : ""}${pool.restarts ? ` · ${pool.restarts} worker restarts` : ""}`;
    ($("exp-json") as HTMLButtonElement).disabled = false;
  } catch (e) {
    if (running.signal.aborted) status.textContent = `stopped at ${progress.done}/${progress.units} units; run again to go on from there`;
    else $("exp-error").textContent = e instanceof Error ? e.message : String(e);
  } finally {
    running = null;
    ($("exp-run") as HTMLButtonElement).disabled = false;
    ($("exp-stop") as HTMLButtonElement).disabled = true;
  }
}

void Promise.all([ready, loadFullCore()]).then(async ([, { shippedExperiments, shippedExperimentText }]) => {
  const sel = $<HTMLSelectElement>("exp-name");
  sel.replaceChildren(
    ...shippedExperiments().map((n) => {
      const opt = document.createElement("option");
      opt.value = opt.textContent = n;
      return opt;
    }),
  );
  sel.value = "first-look";
  sel.addEventListener("change", () => {
    expRobot = "";
    void useExperiment(shippedExperimentText(sel.value)!, `${sel.value}.experiment`);
  });
  const q = new URLSearchParams(location.search);
  const name = q.get("experiment");
  if (name && shippedExperiments().includes(name)) sel.value = name;
  await useExperiment(shippedExperimentText(sel.value)!, `${sel.value}.experiment`);
  // An experiment that was running when the page went away goes on.
  const active = await activeExperiment();
  if (active) {
    expText = active.text;
    expFile = active.file;
    expRobot = active.robotText;
    $("exp-status").textContent = `resuming ${active.file}…`;
    void run(active.text, active.file, active.overrides, active.robotText);
  }
});
$<HTMLInputElement>("exp-upload").addEventListener("change", async (e) => {
  const f = (e.target as HTMLInputElement).files?.[0];
  if (f) await useExperiment(await f.text(), f.name);
});
$<HTMLInputElement>("exp-robot").addEventListener("change", async (e) => {
  const f = (e.target as HTMLInputElement).files?.[0];
  if (!f) return;
  expRobot = await f.text();
  if (expText) await useExperiment(expText, expFile);
});
$("exp-run").addEventListener("click", () => void run(expText, expFile, overrides(), expRobot));
function stop() {
  running?.abort();
  pool.cancel();
  void forgetActive();
}
$("exp-stop").addEventListener("click", stop);
/** For tests: stop the run, or reload the page, as soon as `k` units are stored (a tiny
 * experiment can end between two looks of a test on a fast machine); before a reload, the
 * run's progress goes into sessionStorage ("cosmo-results-before-reload"). */
let actAt: { k: number; act: "stop" | "reload" } | null = null;
$("exp-json").addEventListener("click", () => lastResults && saveBlob(new Blob([lastResults], { type: "application/json" }), `${name}.json`));

// For tests: where a run is, its results, the pool (to kill a worker mid-task).
(window as unknown as { cosmoResults: unknown }).cosmoResults = {
  progress: () => ({ ...progress, running: running !== null }),
  results: () => lastResults,
  poolRestarts: () => pool.restarts,
  crashWorkerAtTask: (n: number, times = 1) => pool.crashAtTask(n, times),
  actAtUnits: (k: number, act: "stop" | "reload") => (actAt = { k, act }),
};
