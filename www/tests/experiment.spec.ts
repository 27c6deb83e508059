// Experiments in the browser: a tiny experiment file runs in the worker pool, plots its box
// plots and gives the results file `cosmo experiment` writes, byte for byte, also with a worker
// killed mid-run; stopping and running again, and reloading, mid-experiment resume from
// IndexedDB and end with the results of an uninterrupted run; a malformed experiment file says where.
import { expect, test, type Page } from "@playwright/test";
import { execFileSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { resolve } from "node:path";

const COSMO = process.env.COSMO_BIN ?? resolve(__dirname, "../../target/debug/cosmo");
const TINY = resolve(__dirname, "../../robots/experiments/tiny.experiment");

function cli(out: string, args: string[] = []): string {
  execFileSync(COSMO, ["experiment", TINY, ...args, "--out", out], { stdio: "ignore" });
  return readFileSync(out, "utf8");
}

const hook = <T>(page: Page, f: string, ...a: number[]) =>
  page.evaluate(([f, a]) => (window as unknown as Record<string, Record<string, (...x: number[]) => unknown>>).cosmoResults[f as string](...(a as number[])), [f, a] as const) as Promise<T>;

test("a tiny experiment plots its box plots and writes the CLI's results", async ({ page }, info) => {
  const errors: string[] = [];
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  await page.goto("./results.html?experiment=tiny");
  await expect(page.locator("#exp-runs")).toHaveValue("2");
  // A worker is killed while it simulates the 7th task: it is replaced, nothing changes.
  await hook(page, "crashWorkerAtTask", 7);
  await page.locator("#exp-run").click();
  await expect(page.locator("#exp-status")).toContainText("done: 6 units", { timeout: 120_000 });
  await expect(page.locator("#exp-status")).toContainText("1 worker restarts");
  const svg = page.locator("#plot svg");
  await expect(svg).toContainText("threshold 50 %");
  await expect(svg.locator('rect[stroke="#1f77b4"][fill="none"]')).toHaveCount(1 + 2 + 1); // + legend
  await expect(svg.locator('rect[stroke="#d62728"][fill="none"]')).toHaveCount(2 + 1);
  expect(await hook<string>(page, "results")).toBe(cli(info.outputPath("tiny.json")));
  await page.screenshot({ path: info.outputPath("experiment.png") });
  expect(errors).toEqual([]);
});

test("stop, run again and reload mid-experiment each go on from the stored units, to the uninterrupted results", async ({ page }, info) => {
  // Three waits of up to two minutes each (before the stop, before the reload, after it) and the CLI's run.
  test.setTimeout(400_000);
  await page.goto("./results.html?experiment=tiny");
  await expect(page.locator("#exp-runs")).toHaveValue("2");
  await page.fill("#exp-runs", "3");
  await page.fill("#exp-plan", "4");
  // 3 healthy runs and 2 × 3 recovery runs. Stopped once two are stored (as the stop button
  // does, from the page as soon as they are: a fast machine ends a tiny experiment between two
  // looks of a test): the stop says where it stopped, and running again resumes those units.
  await page.evaluate(() => (window as unknown as { cosmoResults: { actAtUnits(k: number, a: string): void } }).cosmoResults.actAtUnits(2, "stop"));
  await page.locator("#exp-run").click();
  await expect(page.locator("#exp-status")).toContainText("run again to go on from there", { timeout: 120_000 });
  const stopped = Number((await page.locator("#exp-status").textContent())!.match(/stopped at (\d+)\/9 units/)![1]);
  expect(stopped).toBeGreaterThanOrEqual(2);
  await expect(page.locator("#exp-run")).toBeEnabled();
  // Reloaded once two more are stored.
  await page.evaluate((k) => (window as unknown as { cosmoResults: { actAtUnits(k: number, a: string): void } }).cosmoResults.actAtUnits(k, "reload"), stopped + 2);
  await page.locator("#exp-run").click();
  const before = () => page.evaluate(() => sessionStorage.getItem("cosmo-results-before-reload")).catch(() => null);
  await expect.poll(before, { timeout: 120_000 }).not.toBeNull();
  const again = JSON.parse((await before())!) as { restored: number; done: number };
  // Running again resumed the stopped run's units, and stored two more before the reload.
  expect(again.restored).toBe(stopped);
  expect(again.done).toBeGreaterThanOrEqual(stopped + 2);
  expect(again.restored).toBeLessThan(9);
  await expect(page.locator("#exp-status")).toContainText("done: 9 units", { timeout: 120_000 });
  const p = await hook<{ restored: number }>(page, "progress");
  expect(p.restored).toBeGreaterThanOrEqual(again.restored + 2);
  expect(p.restored).toBeLessThan(9);
  await expect(page.locator("#exp-status")).toContainText(`(${p.restored} resumed)`);
  expect(await hook<string>(page, "results")).toBe(cli(info.outputPath("tiny3.json"), ["--runs", "3", "--plan-iterations", "4"]));
  // Finished: a reload does not run it again.
  await page.reload();
  await expect(page.locator("#exp-status")).toContainText("6 work units at the file's budget");
});

test("a malformed experiment file shows its error at its line", async ({ page }) => {
  await page.goto("./results.html");
  // The default experiment (first-look, one run) is read into the form first.
  await expect(page.locator("#exp-runs")).toHaveValue("1");
  await page.locator("#exp-upload").setInputFiles({ name: "bad.experiment", mimeType: "text/plain", buffer: Buffer.from("name bad\nrobot cross\nruns zero\ncase a 0:fix\n") });
  await expect(page.locator("#exp-error")).toContainText("bad.experiment:3:");
  await page.locator("#exp-upload").setInputFiles({ name: "far.experiment", mimeType: "text/plain", buffer: Buffer.from("name far\nrobot cross\ncase a 42:fix\n") });
  await expect(page.locator("#exp-error")).toContainText("far.experiment:3:");
});
