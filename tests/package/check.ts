// A course's grader in TypeScript against the package's types (tests/package type-checks it
// in a folder where only the installed tarball is known as cosmo-lab).
import * as cosmo from "cosmo-lab";
import type { LearnProgress, PlanReport, Primitive, Robot, SimulationReport } from "cosmo-lab";
import init, { shippedRobotText, simulateJson } from "cosmo-lab/web";

const cross: Robot = cosmo.loadRobot("cross");
const names: string[] = cosmo.shippedRobots();
const gaits: string | undefined = cosmo.shippedGaits("cross");
const primitive: Primitive = "left";
const report: SimulationReport = cosmo.simulate(cross, { gait: gaits, primitive, seconds: 2, failures: "3:fix", failAtS: 1 });
const progress: number = report.progress;
const hash: string = report.trajectory_hash;
const learned: string = cosmo.learn(cross, { primitives: ["forward"], particles: 2, iterations: 1, seconds: 1 }, (p: LearnProgress) => {
  const best: number = p.best;
  return best;
});
const plan: PlanReport = cosmo.plan(cross, learned, { iterations: 1, expansions: 1, seconds: 1, goal: [1, 0] }, ({ done, total }) => done / total);
const coverage: number = plan.coverage_percent;
const steps: unknown[] = cosmo.recover(cross, learned, { failures: "0:fix", threshold: 50, rounds: 0 }).steps;
const states: bigint = cosmo.failureSpaceSize(cross.modules, 3, ["fix"]);

async function page(): Promise<string> {
  await init();
  return simulateJson(shippedRobotText("cross") ?? "", "cross.robot", { seconds: 1 });
}

export { names, progress, hash, coverage, steps, states, page };
