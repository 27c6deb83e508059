// Recovery in the browser: the A5 state machine on the page, its plans and learning runs in the
// worker pool. A tiny recovery with an unreachable threshold runs every phase, draws its
// timeline, detaches the broken module in 3D, and reports what `cosmo recover` reports, in a
// recovery file `cosmo recover --rerun` runs again to the same report.
import { expect, test, type Page } from "@playwright/test";
import { execFileSync, spawnSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { resolve } from "node:path";
import { download, expectPng, expectSvg } from "./download";

const COSMO = process.env.COSMO_BIN ?? resolve(__dirname, "../../target/debug/cosmo");

const hook = <T>(page: Page, f: string) =>
  page.evaluate((f) => (window as unknown as Record<string, Record<string, () => unknown>>).cosmo[f](), f) as Promise<T>;

test("a recovery runs A5 live, detaches in 3D and equals cosmo recover", async ({ page }, info) => {
  // Four plans (2 iterations of at most 3 expansions) and two re-learnings of the cross at the
  // converged physics, and the CLI's recovery twice (its own, and the downloaded file run again):
  // about half a minute here.
  test.setTimeout(240_000);
  const errors: string[] = [];
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  await page.goto("./?robot=cross&fail=4:free");
  await expect.poll(() => hook(page, "robot")).not.toBeNull();
  const set = { "#rec-iterations": 2, "#rec-expansions": 3, "#rec-seconds": 1, "#rec-learn": 1, "#rec-particles": 2, "#rec-rounds": 1, "#rec-threshold": 99, "#rec-seed": 4 };
  for (const [id, v] of Object.entries(set)) await page.fill(id, String(v));
  // Its cost is said before it starts, from the budget.
  await expect(page.locator("#rec-estimate")).toContainText("Cost: at most 4 plans and 2 re-learnings, at most about");
  await page.locator("#rec-run").click();
  // While it runs: a progress bar, the time left, and where it is in the phases.
  await expect(page.locator("#rec-status")).toContainText("left", { timeout: 60_000 });
  await expect.poll(() => page.locator("#rec-progress").evaluate((b) => (b as HTMLProgressElement).value)).toBeGreaterThan(0);
  await expect(page.locator('#rec-phases li[aria-current="step"]')).toHaveCount(1);
  // The timeline shows the step under way while it runs.
  await expect(page.locator("#rec-timeline svg")).toBeVisible();
  await expect(page.locator("#rec-outcome")).toContainText("Outcome: not recovered", { timeout: 120_000 });
  const r = await hook<{ steps: { step: string; modules_before?: number; modules_after?: number; fates?: { fate: string }[] }[]; report: string }>(page, "recovery");
  expect(r.steps.map((s) => s.step)).toEqual(["plan", "relearn", "plan", "detach", "plan", "relearn", "plan"]);
  // Every phase it went through is done; the bar is full.
  await expect(page.locator("#rec-phases li")).toHaveText(
    ["plan the broken robot", "re-learn round 1", "plan after round 1", "detach the broken modules", "plan the detached robot", "re-learn round 1, detached", "plan after round 1, detached"].map((t) => `${t}: done`),
  );
  expect(await page.locator("#rec-progress").evaluate((b) => (b as HTMLProgressElement).value)).toBe(1);
  // One bar per plan, the threshold line.
  await expect(page.locator("#rec-timeline svg rect[fill='#3d7bd9']")).toHaveCount(2);
  await expect(page.locator("#rec-timeline svg rect[fill='#1a9850']")).toHaveCount(2);
  await expect(page.locator("#rec-timeline svg")).toContainText("threshold 99.00 %");
  // Its text reads at its size (it was about 6 px, shrunk to the panel): 11 px type, boxes of 10 px or more.
  const heights = await page.locator("#rec-timeline svg text").evaluateAll((ts) => ts.map((t) => t.getBoundingClientRect().height));
  expect(Math.min(...heights)).toBeGreaterThanOrEqual(10);
  // The detached robot took over in 3D: one module fewer.
  const detach = r.steps.find((s) => s.step === "detach")!;
  expect(detach.modules_after).toBe(detach.modules_before! - 1);
  // The tip (module 4) is detached: it, and only it, rose out of the robot in 3D.
  expect(detach.fates![4].fate).toBe("detached");
  expect(await hook<number[]>(page, "leaving")).toEqual([4]);
  await expect.poll(async () => (await hook<{ modules: number }>(page, "robot")).modules, { timeout: 10_000 }).toBe(detach.modules_after);
  const browser = JSON.parse(r.report);
  const cli = JSON.parse(execFileSync(COSMO, ["recover", "cross", "--fail", "4:free", "--threshold", "99", "--iterations", "2", "--max-expansions", "3", "--learn-iterations", "1", "--particles", "2", "--rounds", "1", "--seconds", "1", "--seed", "4", "--json"], { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] }));
  for (const k of ["outcome", "steps", "initial_coverage_percent", "best_before_detaching_percent", "best_after_detaching_percent", "failures", "gaits", "threshold_percent"])
    expect(browser[k], k).toEqual(cli[k]);
  // The timeline exports as SVG and PNG; the report as the CLI's JSON.
  expectSvg(await download(page, "#rec-svg", info.outputPath("timeline.svg"), "cross-recovery.svg"), "rect", 5);
  expectPng(await download(page, "#rec-png", info.outputPath("timeline.png"), "cross-recovery.png"), 400, 200);
  // The browser's recovery file has the CLI's inputs, and the CLI runs it again to the same report.
  expect(browser.inputs).toEqual(cli.inputs);
  const saved = info.outputPath("recovery.json");
  expect(JSON.parse((await download(page, "#rec-json", saved, "cross-recovery.json")).toString("utf8")).steps).toEqual(cli.steps);
  const again = spawnSync(COSMO, ["recover", "--rerun", saved], { encoding: "utf8" });
  expect(again.status, again.stderr).toBe(0);
  expect(again.stderr).toContain("the same report bit for bit");
  await page.screenshot({ path: info.outputPath("recovery.png") });
  expect(errors).toEqual([]);
});

test("cancel stops a recovery mid-plan, keeps no report, and frees the pool for a plan", async ({ page }, info) => {
  await page.goto("./?robot=cross&fail=4:free");
  await expect.poll(() => hook(page, "robot")).not.toBeNull();
  const set = { "#rec-iterations": 200, "#rec-expansions": 10, "#rec-seconds": 1, "#rec-learn": 1, "#rec-particles": 2, "#rec-rounds": 1, "#rec-threshold": 99, "#rec-seed": 4 };
  for (const [id, v] of Object.entries(set)) await page.fill(id, String(v));
  await page.locator("#rec-run").click();
  await expect(page.locator("#rec-status")).toContainText(/iteration [2-9]\/200/, { timeout: 60_000 });
  await page.locator("#rec-cancel").click();
  await expect(page.locator("#rec-status")).toHaveText("cancelled");
  await expect(page.locator("#rec-run")).toBeEnabled();
  await expect(page.locator("#rec-json")).toBeDisabled();
  await expect(page.locator("#rec-outcome")).toHaveText("");
  const r = await hook<{ running: boolean; report: string | null }>(page, "recovery");
  expect(r.running).toBe(false);
  expect(r.report).toBeNull();
  // The pool is free and clean: a plan of the broken cross runs and is the CLI's tree (a recovery
  // still running would hold the pool, and the plan would fail).
  await page.fill("#plan-iterations", "2");
  await page.fill("#plan-expansions", "2");
  await page.fill("#plan-seconds", "2");
  await page.fill("#plan-seed", "3");
  await page.locator("#plan-run").click();
  await expect(page.locator("#plan-status")).toContainText("done: 2/2 iterations", { timeout: 60_000 });
  const browser = JSON.parse((await page.evaluate(() => (window as unknown as { cosmo: { planReport(): string } }).cosmo.planReport()))!);
  const out = info.outputPath("plan.json");
  execFileSync(COSMO, ["plan", "cross", "--fail", "4:free", "--iterations", "2", "--max-expansions", "2", "--seconds", "2", "--seed", "3", "--json", "--out", out], { stdio: "ignore" });
  const cli = JSON.parse(readFileSync(out, "utf8"));
  for (const key of ["vertices", "edges", "cells", "failures"]) expect(browser[key], key).toEqual(cli[key]);
});
