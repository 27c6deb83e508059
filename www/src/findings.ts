// The shipped findings: the failure experiments' results files from docs/results, which the
// build copies into dist/ (the `?url` imports), shown on results.html before anything is run.
// Each caption is made from its file (what was run, at what physics, what came out), so it
// cannot say something the file does not; a line of lead says what the experiment asks.
import crossUrl from "../../docs/results/cross.json?url";
import dogUrl from "../../docs/results/dog.json?url";
import sShapeUrl from "../../docs/results/s-shape.json?url";
import crossThesisUrl from "../../docs/results/thesis/cross-healthy.json?url";
import dogThesisUrl from "../../docs/results/thesis/dog-healthy.json?url";
import sShapeThesisUrl from "../../docs/results/thesis/s-shape-healthy.json?url";

export interface Finding {
  name: string;
  url: string;
  lead: string;
}

/** A tab of a robot's healthy runs at the thesis's budget (docs/results/thesis). */
function healthyAtThesisBudget(robot: string, url: string): Finding {
  return {
    name: `${robot}, thesis budget`,
    url,
    lead: `The healthy ${robot} at the thesis's planning budget, with its gaits of the thesis's learning budget (20 × 200 per primitive): how much of the floor does it cover, and what threshold does that set for its failure cases?`,
  };
}

export const FINDINGS: Finding[] = [
  {
    name: "cross",
    url: crossUrl,
    lead: "The cross (a centre and four arms of two modules): which of its 14 failure cases, a module set stuck or limp, does it cope with?",
  },
  {
    name: "dog",
    url: dogUrl,
    lead: "The dog (a spine with a head, a tail and legs): its 10 cases break the head, the tail, both, a leg or the belly.",
  },
  {
    name: "s-shape",
    url: sShapeUrl,
    lead: "The s-shape (a bent line of modules): its 4 cases break an end module or the middle one, stuck or limp.",
  },
  healthyAtThesisBudget("cross", crossThesisUrl),
  healthyAtThesisBudget("dog", dogThesisUrl),
  healthyAtThesisBudget("s-shape", sShapeThesisUrl),
];

interface Run { before_detaching_percent: number; after_detaching_percent: number | null; outcome: string }
export interface ResultsSummary {
  robot: string;
  threshold_percent: number;
  healthy: { coverage_percent: number }[];
  cases: { name: string; runs: Run[] }[];
  experiment: { runs: number; margin_percent?: number; threshold_percent?: number | null; budget: { plan_iterations: number; max_expansions: number; primitive_seconds: number; learn_iterations: number; particles: number; rounds: number } };
  physics?: { dt_s: number; solver_iterations: number; pgs_iterations: number } | null;
}

const median = (v: number[]) => {
  const s = [...v].sort((a, b) => a - b);
  const n = s.length;
  return n === 0 ? NaN : n % 2 ? s[(n - 1) / 2] : (s[n / 2 - 1] + s[n / 2]) / 2;
};
const pct = (v: number) => `${Number(v.toFixed(2))} %`;

/** What a results file says, in sentences: its budget and physics, the healthy robot's coverage
 * and threshold, how its recoveries came out, and whether keeping or detaching did better. */
export function caption(r: ResultsSummary): string[] {
  const b = r.experiment.budget;
  const runs = r.cases.flatMap((c) => c.runs);
  const count = (o: string) => runs.filter((x) => x.outcome === o).length;
  const p = r.physics;
  const physics = p
    ? `at the converged physics (steps of 1/${Math.round(1 / p.dt_s)} s, ${p.solver_iterations} solver iterations × ${p.pgs_iterations} passes)`
    : "at the old default physics (1/60 s × 9 × 1), which is not converged: read it with care";
  let keeping = 0;
  let detaching = 0;
  for (const c of r.cases) {
    const before = median(c.runs.map((x) => x.before_detaching_percent));
    const after = median(c.runs.flatMap((x) => (x.after_detaching_percent == null ? [] : [x.after_detaching_percent])));
    if (before > after) keeping++;
    else if (after > before) detaching++;
  }
  const ties = r.cases.length - keeping - detaching;
  const n = (k: number, one: string, many: string) => `${k} ${k === 1 ? one : many}`;
  const relearning = b.rounds === 0 ? "no re-learning" : `re-learning ${b.particles} particles × ${b.learn_iterations} iterations, at most ${n(b.rounds, "round", "rounds")}`;
  const planning = `${b.plan_iterations} plan iterations, at most ${b.max_expansions} expansions, ${b.primitive_seconds} s primitives`;
  // The thesis's budgets (method §5, §6, §9): 300 × 10 × 15 s plans, 20 × 200 re-learning, 3 rounds.
  const thesisPlans = b.plan_iterations === 300 && b.max_expansions === 10 && b.primitive_seconds === 15;
  const thesisLearning = b.particles === 20 && b.learn_iterations === 200 && b.rounds === 3;
  const given = r.experiment.threshold_percent;
  const how = given != null ? "given by the experiment" : `${n(r.experiment.margin_percent ?? 2, "point", "points")} under the lowest`;
  const healthy = r.healthy.map((h) => h.coverage_percent);
  const covers = `The healthy robot's ${healthy.length === 1 ? "plan covers" : "plans cover"} ${healthy.length > 3 ? `${pct(Math.min(...healthy))} to ${pct(Math.max(...healthy))} (median ${pct(median(healthy))})` : healthy.map(pct).join(", ")} of the floor around it; the threshold, ${how}, is ${pct(r.threshold_percent)}.`;
  if (r.cases.length === 0) {
    // `cosmo experiment --healthy-only`: the healthy runs, no case, nothing re-learned.
    return [`The healthy robot alone, ${n(r.experiment.runs, "run", "runs")} (no failure case), ${physics}; ${thesisPlans ? "the thesis's planning budget" : "a reduced planning budget"} (${planning}).`, covers];
  }
  const budget = thesisPlans && thesisLearning ? `the thesis's budget (${planning}, ${relearning})` : thesisPlans ? `the thesis's planning budget (${planning}) with ${relearning}` : `a reduced budget (${planning}, ${relearning})`;
  return [
    `${n(r.cases.length, "failure case", "failure cases")} × ${n(r.experiment.runs, "run", "runs")}, ${physics}; ${budget}.`,
    covers,
    `Of ${n(runs.length, "recovery", "recoveries")}, ${count("healthy_enough")} ${count("healthy_enough") === 1 ? "was healthy enough as it was" : "were healthy enough as they were"}, ${count("recovered_by_relearning")} recovered by re-learning their gaits, ${count("recovered_by_detaching")} by detaching the broken modules, and ${count("not_recovered")} not at all.`,
    `By the median of a case's runs, keeping the broken modules (blue) beats detaching them (red) in ${keeping} of ${r.cases.length} cases, detaching wins in ${detaching}${ties ? `, ${n(ties, "tie", "ties")}` : ""}.`,
  ];
}
