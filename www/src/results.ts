// The results viewer: a results file made by the CLI (`cosmo experiment --out`, or merged
// shards from a cluster) loads here and plots as SPEC §9 box plots, with its table; the plot
// exports as SVG and PNG and the results as the CLI's CSV. The core checks the file.
import init, { resultsCsv } from "../pkg/cosmo.js";
import { boxPlot, downloadPng, downloadSvg, save, type BoxGroup } from "./boxplot";

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
interface Run { run: number; seed: number; initial_percent: number; before_detaching_percent: number; after_detaching_percent: number | null; outcome: string; modules_after_detaching: number | null }
interface Results {
  experiment: { name: string; runs: number };
  robot: string;
  threshold_percent: number;
  healthy: { coverage_percent: number }[];
  cases: { name: string; failures: string; runs: Run[] }[];
  shard: { index: number; count: number } | null;
}

let svg: SVGSVGElement | null = null;
let csv = "";
let name = "results";
const ready = init();

async function show(text: string, file: string) {
  await ready;
  $("error").textContent = "";
  try {
    csv = resultsCsv(text, file); // the core's check: a file that is not results says where
  } catch (e) {
    $("error").textContent = e instanceof Error ? e.message : String(e);
    return;
  }
  const r = JSON.parse(text) as Results;
  name = file.replace(/\.json$/, "");
  const groups: BoxGroup[] = [
    { label: "healthy", before: r.healthy.map((h) => h.coverage_percent), after: [] },
    ...r.cases.map((c) => ({
      label: c.name,
      before: c.runs.map((x) => x.before_detaching_percent),
      after: c.runs.flatMap((x) => (x.after_detaching_percent == null ? [] : [x.after_detaching_percent])),
    })),
  ];
  const shard = r.shard ? ` (shard ${r.shard.index}/${r.shard.count})` : "";
  svg = boxPlot(`${r.experiment.name}: ${r.experiment.runs} runs per case${shard}`, groups, r.threshold_percent);
  $("plot").replaceChildren(svg);
  const table = $("table");
  const row = (cells: string[], tag = "td") => {
    const tr = document.createElement("tr");
    for (const c of cells) {
      const td = document.createElement(tag);
      td.textContent = c; // text from the file, never HTML
      tr.append(td);
    }
    return tr;
  };
  table.replaceChildren(
    row(["case", "failures", "run", "initial %", "keeping %", "after detaching %", "modules after", "outcome"], "th"),
    ...r.cases.flatMap((c) =>
      c.runs.map((x) =>
        row([c.name, c.failures, String(x.run), x.initial_percent.toFixed(1), x.before_detaching_percent.toFixed(1), x.after_detaching_percent?.toFixed(1) ?? "", String(x.modules_after_detaching ?? ""), x.outcome.replace(/_/g, " ")]),
      ),
    ),
  );
  for (const id of ["svg", "png", "csv"]) ($(id) as HTMLButtonElement).disabled = false;
  $("status").textContent = `${r.robot}: ${r.cases.length} cases, ${r.cases.reduce((a, c) => a + c.runs.length, 0)} runs, threshold ${r.threshold_percent.toFixed(1)} %`;
}

$<HTMLInputElement>("load").addEventListener("change", async (e) => {
  const f = (e.target as HTMLInputElement).files?.[0];
  if (f) await show(await f.text(), f.name);
});
window.addEventListener("dragover", (e) => e.preventDefault());
window.addEventListener("drop", async (e) => {
  e.preventDefault();
  const f = e.dataTransfer?.files[0];
  if (f) await show(await f.text(), f.name);
});
$("svg").addEventListener("click", () => svg && downloadSvg(svg, `${name}.svg`));
$("png").addEventListener("click", () => svg && void downloadPng(svg, `${name}.png`));
$("csv").addEventListener("click", () => save(new Blob([csv], { type: "text/csv" }), `${name}.csv`));
