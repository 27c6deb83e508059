// Learning in the browser: the optimiser on the page, evaluations in the worker pool. A small
// run draws its convergence plot and gives exactly the gait file `cosmo learn` writes for the
// same options; killing a worker mid-run changes nothing, and a task that keeps crashing stops the
// run with a message.
import { expect, test, type Page } from "@playwright/test";
import { execFileSync } from "node:child_process";
import { resolve } from "node:path";
import { readFileSync, writeFileSync } from "node:fs";
import { download, expectPng, expectSvg } from "./download";

const COSMO = process.env.COSMO_BIN ?? resolve(__dirname, "../../target/debug/cosmo");

function native(args: string[]): string {
  return execFileSync(COSMO, ["learn", "cross", ...args], { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
}

const hook = (page: Page, f: string) =>
  page.evaluate((f) => (window as unknown as Record<string, Record<string, () => unknown>>).cosmo[f](), f);

async function setUp(page: Page, particles: number, iterations: number, seed: number) {
  await page.goto("./?robot=cross");
  await expect.poll(() => hook(page, "robot")).not.toBeNull();
  for (const p of ["backward", "left", "right"]) await page.locator(`input[name="prim"][value="${p}"]`).uncheck();
  await page.locator('input[name="prim"][value="forward"]').check();
  await page.fill("#particles", String(particles));
  await page.fill("#iterations", String(iterations));
  await page.fill("#seconds", "2");
  await page.fill("#seed", String(seed));
}

test("a small learning run draws its plot and equals the native run", async ({ page }, info) => {
  const errors: string[] = [];
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  await page.goto("./?robot=cross");
  // The default budget (the thesis's 20 × 200 trials of 15 s) says what it costs before it runs,
  // at the test machine's rate in a browser that has measured none.
  await expect(page.locator("#learn-estimate")).toContainText("Cost: 4000 trials of 15 s, at most about");
  await expect(page.locator("#learn-estimate")).toContainText("at the rate of our 2-core test machine: a long run");
  await setUp(page, 4, 3, 5);
  await expect(page.locator("#learn-estimate")).toContainText("Cost: 12 trials of 2 s");
  await expect(page.locator("#learn-estimate")).not.toContainText("long run");
  await page.locator("#learn-run").click();
  await expect(page.locator("#learn-status")).toContainText("done in", { timeout: 60_000 });
  // After a run, the estimate is at the rate it measured here.
  await expect(page.locator("#learn-estimate")).toContainText("at the rate the last run measured in this browser");
  expect(await hook(page, "plottedIterations")).toBe(3);
  await expect(page.locator("#convergence canvas")).toHaveCount(1);
  const browser = (await hook(page, "learned")) as string;
  const cli = native(["--primitive", "forward", "--particles", "4", "--iterations", "3", "--seconds", "2", "--seed", "5"]);
  expect(browser).toBe(cli);
  // The learned gait reproduces its fitness in `cosmo simulate`, bit for bit.
  const file = info.outputPath("learned.json");
  writeFileSync(file, browser);
  const sim = JSON.parse(execFileSync(COSMO, ["simulate", "cross", "--gait", file, "--primitive", "forward", "--seconds", "2", "--json"], { encoding: "utf8" }));
  expect(sim.progress).toBe(JSON.parse(browser).primitives.forward.fitness);
  // The convergence plot exports as SVG (a path per series) and PNG.
  expectSvg(await download(page, "#conv-svg", info.outputPath("convergence.svg"), "cross-convergence.svg"), "path", 2, ["#3d7bd9"]);
  expectPng(await download(page, "#conv-png", info.outputPath("convergence.png"), "cross-convergence.png"), 200, 150);
  // The learned gaits are offered beside the shipped ones, not swapped in unasked (a small
  // run's gaits walk worse, and have one primitive of four): the robot keeps its gaits, and
  // nothing is kept for another page (a reload) to find.
  // Its fitness (2 s trials) is not set beside the shipped gaits' (15 s trials) as if comparable.
  await expect(page.locator("#learn-compare")).toContainText(`forward ${JSON.parse(browser).primitives.forward.fitness.toFixed(2)} units (shipped gaits: `);
  await expect(page.locator("#learn-compare")).toContainText("in 15 s trials of the healthy robot: not the same test");
  await expect(page.locator("#learn-compare")).toContainText("Learned, in 2 s trials of the healthy robot");
  // The convergence plot's iteration axis is whole iterations; off the plot its legend shows
  // the latest values, not "--".
  const ticks = (await hook(page, "convergenceTicks")) as string[];
  expect(ticks.length).toBeGreaterThan(0);
  for (const t of ticks) expect(t).toMatch(/^\d+$/);
  const legend = await page.locator("#convergence .u-legend .u-value").allTextContents();
  expect(legend.length).toBe(3);
  expect(legend).not.toContain("--");
  expect(legend[0]).toBe("3");
  await expect(page.locator("#learn-compare")).toContainText("These gaits have no backward, left, right");
  await expect(page.locator("#gait-source")).toHaveText("shipped gaits");
  const other = await page.context().newPage();
  await other.goto("./?robot=cross");
  await expect(other.locator("#gait-source")).toHaveText("shipped gaits");
  await other.close();
  // Used, they drive the robot and are kept in this browser.
  await page.getByRole("button", { name: "use these gaits" }).click();
  await expect(page.locator("#gait-source")).toContainText("learned here");
  await expect(page.locator("#learn-offer")).toBeHidden();
  await page.reload();
  await expect(page.locator("#gait-source")).toContainText("learned here (kept in this browser)");
  await page.screenshot({ path: info.outputPath("learned.png") });
  await page.getByRole("button", { name: "shipped gaits" }).click();
  await expect(page.locator("#gait-source")).toHaveText("shipped gaits");
  expect(errors).toEqual([]);
});

test("a worker killed mid-run is replaced and the result does not change", async ({ page }) => {
  await setUp(page, 4, 3, 11);
  // The 6th task (in the second iteration) goes to its worker broken: it throws there, uncaught,
  // the worker dies (its onerror, as a wasm trap would), and the task runs again on a new one.
  await page.evaluate(() => (window as unknown as { cosmo: { crashWorkerAtTask(n: number): void } }).cosmo.crashWorkerAtTask(6));
  await page.locator("#learn-run").click();
  await expect(page.locator("#learn-status")).toContainText("done in", { timeout: 60_000 });
  await expect(page.locator("#learn-status")).toContainText("1 worker restart");
  expect(await hook(page, "poolRestarts")).toBe(1);
  const browser = (await hook(page, "learned")) as string;
  const cli = native(["--primitive", "forward", "--particles", "4", "--iterations", "3", "--seconds", "2", "--seed", "11"]);
  expect(browser).toBe(cli);
});

test("a task that crashes two workers stops the run with a message, and the next run works", async ({ page }) => {
  await setUp(page, 4, 2, 5);
  await page.evaluate(() => (window as unknown as { cosmo: { crashWorkerAtTask(n: number, times: number): void } }).cosmo.crashWorkerAtTask(3, 2));
  await page.locator("#learn-run").click();
  await expect(page.locator("#error")).toContainText("task 3 of 4 crashed two workers", { timeout: 60_000 });
  await expect(page.locator("#learn-run")).toBeEnabled();
  expect(await hook(page, "poolRestarts")).toBe(2);
  // The page goes on: the same run again, with the two replaced workers, is the CLI's.
  await page.locator("#learn-run").click();
  await expect(page.locator("#learn-status")).toContainText("done in", { timeout: 60_000 });
  const cli = native(["--primitive", "forward", "--particles", "4", "--iterations", "2", "--seconds", "2", "--seed", "5"]);
  expect(await hook(page, "learned")).toBe(cli);
});

test("cancel stops learning mid-run and offers nothing; the next run is the CLI's, downloads as its gait file, and discards", async ({ page }, info) => {
  await setUp(page, 4, 300, 5);
  await page.locator("#learn-run").click();
  // At least two iterations in (the status can step over any one of them between two looks).
  await expect
    .poll(async () => Number(/forward (\d+)\/300/.exec(await page.locator("#learn-status").innerText())?.[1] ?? 0), {
      timeout: 60_000,
    })
    .toBeGreaterThanOrEqual(2);
  await page.locator("#learn-cancel").click();
  await expect(page.locator("#learn-status")).toHaveText("cancelled");
  await expect(page.locator("#learn-run")).toBeEnabled();
  await expect(page.locator("#learn-cancel")).toBeDisabled();
  await expect(page.locator("#learn-offer")).toBeHidden();
  expect(await hook(page, "learned")).toBeNull();
  expect(await hook(page, "plottedIterations")).toBeLessThan(300);
  // Nothing of the cancelled batch reaches the next run: it is the CLI's, byte for byte.
  await page.fill("#iterations", "2");
  await page.locator("#learn-run").click();
  await expect(page.locator("#learn-status")).toContainText("done in", { timeout: 60_000 });
  const cli = native(["--primitive", "forward", "--particles", "4", "--iterations", "2", "--seconds", "2", "--seed", "5"]);
  expect(await hook(page, "learned")).toBe(cli);
  // The offer downloads the learned gaits as the file `cosmo learn` writes, byte for byte; the
  // gaits driving the robot download as their own file (the shipped one).
  await expect(page.locator("#learn-offer")).toBeVisible();
  expect((await download(page, "#learn-download", info.outputPath("learned.json"), "cross-learned-gaits.json")).toString("utf8")).toBe(cli);
  const shipped = readFileSync(resolve(__dirname, "../../robots/gaits/cross.json"), "utf8");
  expect((await download(page, "#gait-download", info.outputPath("driving.json"), "cross-gaits.json")).toString("utf8")).toBe(shipped);
  // "discard them": the offer goes, the robot keeps its gaits, and nothing is kept for a reload.
  await page.getByRole("button", { name: "discard them" }).click();
  await expect(page.locator("#learn-offer")).toBeHidden();
  await expect(page.locator("#gait-source")).toHaveText("shipped gaits");
  expect((await download(page, "#gait-download", info.outputPath("after.json"))).toString("utf8")).toBe(shipped);
  await page.reload();
  await expect.poll(() => hook(page, "robot")).not.toBeNull();
  await expect(page.locator("#gait-source")).toHaveText("shipped gaits");
});
