// A markdown summary of experiment results (`cosmo experiment --out`): per case the median and
// range of coverage keeping and after detaching the broken modules, the outcomes, and the
// fix-joint versus free-joint and keep versus detach tallies. Usage: node summarise-results.mjs R.json...
import { readFileSync } from "node:fs";

const med = (v) => {
  const s = [...v].sort((a, b) => a - b);
  return s.length ? (s.length % 2 ? s[s.length >> 1] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2) : NaN;
};
const f = (x) => (Number.isFinite(x) ? x.toFixed(1) : "–");
const SHORT = { healthy_enough: "ok", recovered_by_relearning: "relearn", recovered_by_detaching: "detach", not_recovered: "no" };

for (const file of process.argv.slice(2)) {
  const r = JSON.parse(readFileSync(file, "utf8"));
  const e = r.experiment;
  const b = e.budget;
  const healthy = r.healthy.map((h) => h.coverage_percent);
  console.log(`### ${e.name} (${r.robot}, ${r.modules} modules)\n`);
  console.log(`${e.runs} runs per case; plans of ${b.plan_iterations} iterations, ${b.primitive_seconds} s primitives; re-learning ${b.particles} particles × ${b.learn_iterations} iterations, at most ${b.rounds} rounds. Healthy coverage ${healthy.map(f).join(", ")} % → threshold ${f(r.threshold_percent)} %.\n`);
  console.log("| case | failures | initial | keeping (best) | after detaching (best) | modules after | outcomes |");
  console.log("|---|---|---|---|---|---|---|");
  const tally = { fix: { keep: [], det: [], rec: 0, n: 0 }, free: { keep: [], det: [], rec: 0, n: 0 } };
  let detachBetter = 0, keepBetter = 0, same = 0;
  for (const c of r.cases) {
    const init = c.runs.map((x) => x.initial_percent);
    const keep = c.runs.map((x) => x.before_detaching_percent);
    const det = c.runs.map((x) => x.after_detaching_percent).filter((x) => x != null);
    const outcomes = {};
    for (const x of c.runs) outcomes[SHORT[x.outcome]] = (outcomes[SHORT[x.outcome]] ?? 0) + 1;
    const mods = [...new Set(c.runs.map((x) => x.modules_after_detaching))].join("/");
    const range = (v) => `${f(med(v))} (${f(Math.min(...v))}–${f(Math.max(...v))})`;
    console.log(`| ${c.name} | ${c.failures} | ${range(init)} | ${range(keep)} | ${det.length ? range(det) : "–"} | ${mods} | ${Object.entries(outcomes).map(([k, n]) => `${k} ${n}`).join(", ")} |`);
    const kind = c.failures.includes("free") ? "free" : "fix";
    tally[kind].keep.push(...keep);
    tally[kind].det.push(...det);
    tally[kind].rec += c.runs.filter((x) => x.outcome !== "not_recovered").length;
    tally[kind].n += c.runs.length;
    for (const x of c.runs) {
      if (x.after_detaching_percent == null) continue;
      if (x.after_detaching_percent > x.before_detaching_percent) detachBetter++;
      else if (x.after_detaching_percent < x.before_detaching_percent) keepBetter++;
      else same++;
    }
  }
  console.log("");
  for (const k of ["fix", "free"]) {
    const t = tally[k];
    if (t.n) console.log(`- ${k}-joint: median coverage keeping ${f(med(t.keep))} %, after detaching ${f(med(t.det))} %; ${t.rec} of ${t.n} runs reach the threshold.`);
  }
  console.log(`- per run, detaching beat keeping in ${detachBetter}, keeping beat detaching in ${keepBetter}, equal in ${same}.\n`);
}
