// The Go to panel (method §11): click the ground, the robot plans (in the pool) and walks there;
// a module clicked during the walk breaks, the detector names it from the servos (the hinge plot
// marks it, the page says it), the robot plans again and arrives. The route is `cosmo route`'s
// with the same options and that break time, bit for bit. A link (an embed) or a lesson step
// with a goal walks there on its own.
import { expect, test, type Page } from "@playwright/test";
import { execFileSync } from "node:child_process";
import { resolve } from "node:path";
import { writeFileSync } from "node:fs";

const COSMO = process.env.COSMO_BIN ?? resolve(__dirname, "../../target/debug/cosmo");

const hook = <T>(page: Page, f: string, ...args: number[]) =>
  page.evaluate(([f, args]) => (window as unknown as Record<string, Record<string, (...a: number[]) => unknown>>).cosmo[f as string](...(args as number[])), [f, args] as const) as Promise<T>;

interface Route {
  running: boolean;
  time?: number;
  report: {
    goal: [number, number];
    reached: boolean;
    failures: string;
    fail_at_s: number;
    plans: { why: string; model_failures: string }[];
    detections: { detection: { module: number; kind: string; time_s: number }; correct: boolean; delay_s: number | null }[];
  };
}

test("go to: a module broken on the way is named from its servos, planned around, and the goal reached, as cosmo route does it", async ({ page }, info) => {
  test.setTimeout(240_000);
  await page.goto("./?robot=cross");
  await expect.poll(() => hook(page, "robot")).not.toBeNull();
  // tests/route.rs's small route: 5 s primitives, a goal 6 units ahead, a world unlike the model.
  const fields = { iterations: 6, expansions: 2, seconds: 5, radius: 1.5, seed: 1, friction: 0.8, gain: 0.9, noise: 0.02 };
  for (const [id, v] of Object.entries(fields)) await page.fill(`#goto-${id}`, String(v));
  await page.selectOption("#goto-speed", "1");
  await page.locator("#goto-run").click();
  await expect(page.locator("#goto-status")).toHaveText("click the ground where the robot should go");
  const ground = (await hook<[number, number]>(page, "groundPoint", 6, 0))!;
  await page.mouse.click(ground[0], ground[1]);
  // It plans, then walks: break a module once a second of the walk has gone by.
  await expect.poll(async () => (await hook<Route | null>(page, "route"))?.time ?? 0, { timeout: 120_000 }).toBeGreaterThan(1);
  for (let tries = 0; tries < 5; tries++) {
    const at = (await hook<[number, number]>(page, "screenPoint", 2))!;
    await page.mouse.click(at[0], at[1]);
    if ((await hook<Route>(page, "route")).report.failures !== "") break;
  }
  const broken = (await hook<Route>(page, "route")).report;
  const [m, kind] = broken.failures.split(":");
  expect(kind).toBe("fix");
  await expect(page.locator("#goto-detected")).toContainText(`Module ${m} broke (stuck (fix-joint))`);
  // The rest of the walk at ×16 (the speed is only how fast the page walks it).
  await page.selectOption("#goto-speed", "16");
  if (process.env.GOTO_SHOT) {
    await expect(page.locator("#goto-detected")).toContainText("Detected", { timeout: 60_000 });
    await page.screenshot({ path: process.env.GOTO_SHOT, fullPage: true });
  }
  await expect.poll(async () => (await hook<Route>(page, "route")).running, { timeout: 180_000 }).toBe(false);
  const route = await hook<Route>(page, "route");
  const r = route.report;
  // Named from the servos: that module, stuck, after the break.
  expect(r.detections.length).toBe(1);
  expect(r.detections[0].correct).toBe(true);
  expect(r.detections[0].detection.module).toBe(Number(m));
  await expect(page.locator("#goto-detected")).toContainText(new RegExp(`Detected: module ${m} stuck \\(fix-joint\\), \\d+\\.\\d s after it broke`));
  // The hinge plot shows the broken module, with the break and the alarm marked.
  await expect(page.locator("#hinge-module")).toHaveValue(m);
  const marks = await hook<{ t: number; text: string }[]>(page, "hingeMarks");
  expect(marks.map((k) => k.text)).toEqual([`module ${m} broke`, `alarm: module ${m} fix`]);
  expect(marks[1].t).toBe(r.detections[0].detection.time_s);
  // The planner was told from the alarm on, and the robot got there.
  const told = r.plans.findIndex((p) => p.why === "detection");
  expect(told).toBeGreaterThan(0);
  expect(r.plans.slice(told).every((p) => p.model_failures === broken.failures)).toBe(true);
  expect(r.reached).toBe(true);
  await expect(page.locator("#goto-status")).toContainText("reached the goal in");
  // The CLI's route with the same options and that break time: the same report, bit for bit.
  // The clicked point, to a hundredth of a unit (about (6, 0)), is the goal.
  expect(Math.hypot(r.goal[0] - 6, r.goal[1])).toBeLessThan(0.5);
  expect(r.goal.map((v) => Math.round(v * 100) / 100)).toEqual(r.goal);
  const args = ["route", "cross", "--goal", `${r.goal[0]},${r.goal[1]}`, "--radius", "1.5", "--iterations", "6", "--max-expansions", "2", "--seconds", "5", "--seed", "1"];
  args.push("--world", "friction=0.8,servo-gain=0.9,noise=0.02", "--fail", broken.failures, "--fail-at", String(r.fail_at_s), "--json");
  const native = JSON.parse(execFileSync(COSMO, args, { encoding: "utf8" }));
  writeFileSync(info.outputPath("route.json"), JSON.stringify(r, null, 2));
  expect(r).toEqual(native);
  // Back to the live robot.
  await page.locator("#goto-live").click();
  await expect(page.locator("#goto-live")).toBeDisabled();
});

test("a link with a goal walks there on its own, embedded too; the lesson's step does", async ({ page }) => {
  test.setTimeout(180_000);
  await page.setViewportSize({ width: 800, height: 500 });
  await page.goto("./?robot=cross&goto=3.5,0&embed=1");
  await expect(page.locator("#embed-goto")).toContainText("reached the goal in", { timeout: 120_000 });
  const r = await hook<Route>(page, "route");
  expect(r.report.reached).toBe(true);
  expect(r.report.detections).toEqual([]);
  // The lesson's step fills the panel and sets off for its goal.
  await page.setViewportSize({ width: 1400, height: 900 });
  await page.goto("./?lesson=cross&step=8");
  await expect(page.locator("#goto")).toHaveClass(/lesson-focus/);
  await expect(page.locator("#goto-iterations")).toHaveValue("30");
  await expect.poll(async () => (await hook<Route | null>(page, "route"))?.running).toBe(true);
  await expect(page.locator("#goto-status")).toContainText("planning");
});
