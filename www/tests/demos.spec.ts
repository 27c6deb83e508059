// The teaching demos render, step, run and report; a malformed map shows its error's line.
import { expect, test, type Page } from "@playwright/test";
import { download, expectPng, expectSvg } from "./download";
import { readFileSync } from "node:fs";

const status = (page: Page) => page.locator("#status");
async function ran(page: Page) {
  await page.waitForFunction(() => (window as unknown as { demoDone?: number }).demoDone != null, null, { timeout: 60_000 });
}

test("the basic RRT grows in 2D boxes and bowls, step by step and to 20, 200 and 2000 iterations", async ({ page }, info) => {
  const errors: string[] = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto("./demos.html?demo=rrt2d&seed=3");
  await expect(status(page)).toContainText("0 iterations, 1 vertex, the start: press step or run");
  // Before any iteration the start is drawn to be seen (a dot with its name, not a 3 px square).
  const dark = await page.evaluate(() => {
    const c = document.getElementById("canvas") as HTMLCanvasElement;
    const d = c.getContext("2d")!.getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 200 && d[i] < 80 && d[i + 1] < 80 && d[i + 2] < 80) n++;
    return n;
  });
  expect(dark).toBeGreaterThan(60);
  // The run-to buttons stand apart.
  const [b20, b200] = [(await page.locator('[data-target="20"]').boundingBox())!, (await page.locator('[data-target="200"]').boundingBox())!];
  expect(b200.x - (b20.x + b20.width)).toBeGreaterThanOrEqual(3);
  await page.click("#step");
  await expect(status(page)).toContainText("1 iterations");
  await page.click('[data-target="20"]');
  await ran(page);
  await expect(status(page)).toContainText("20 iterations");
  await page.evaluate(() => delete (window as unknown as { demoDone?: number }).demoDone);
  await page.click('[data-target="2000"]');
  await ran(page);
  await expect(status(page)).toContainText("2000 iterations");
  await expect(status(page)).toContainText("goal reached");
  await page.screenshot({ path: info.outputPath("rrt2d.png") });
  // The drawing downloads as a PNG named after the demo, seed and iterations.
  const [dl] = await Promise.all([page.waitForEvent("download"), page.click("#png")]);
  expect(dl.suggestedFilename()).toBe("cosmo-rrt2d-seed3-2000.png");
  const png = info.outputPath("export.png");
  await dl.saveAs(png);
  expect(readFileSync(png).subarray(1, 4).toString()).toBe("PNG");
  // The bowl's own run, not the box's status left on the page: its drawing replaces the box's
  // (another region, another tree) before its status is read.
  const drawing = () => page.locator("#canvas").evaluate((c) => (c as HTMLCanvasElement).toDataURL());
  const box = await drawing();
  await page.selectOption("#region", "bowl");
  await expect.poll(drawing, { timeout: 60_000 }).not.toBe(box);
  await expect(status(page)).toContainText("2000 iterations");
  await page.screenshot({ path: info.outputPath("rrt2d-bowl.png") });
  await page.click("#reset");
  await expect(status(page)).toContainText("0 iterations, 1 vertex, the start: press step or run");
  expect(errors).toEqual([]);
});

test("the 3D RRT, the differential drive and PSO render; the seed is in the URL", async ({ page }, info) => {
  await page.goto("./demos.html?demo=rrt3d&seed=4&embed=1");
  await expect(page.locator("#view3d canvas")).toHaveCount(1);
  await page.click("#run");
  await ran(page);
  await expect(status(page)).toContainText("200 iterations");
  await page.screenshot({ path: info.outputPath("rrt3d.png") });

  await page.click('[data-demo="diff"]');
  await expect(page).toHaveURL(/demo=diff&seed=4/);
  await page.selectOption("#map", "wall");
  await expect(status(page)).toContainText("0 iterations");
  await page.evaluate(() => delete (window as unknown as { demoDone?: number }).demoDone);
  await page.click("#run");
  await ran(page);
  await expect(status(page)).toContainText("goal reached");
  // Draw an obstacle with three clicks and close it: the map text gains its line.
  const box = (await page.locator("#canvas").boundingBox())!;
  for (const [x, y] of [[20, 40], [30, 40], [25, 50]]) await page.mouse.click(box.x + (x / 100) * box.width, box.y + (1 - y / 100) * box.height);
  await page.click("#close-polygon");
  await expect(page.locator("#map-text")).toHaveValue(/obstacle 20 40 {2}30 40 {2}25 50/);
  await page.screenshot({ path: info.outputPath("diff.png") });
  // A malformed map: the error names its line, as text.
  await page.locator("#map-text").fill("start 10 10\ngoal 90 90\nobstacle 1 2 3\n");
  await expect(page.locator("#map-error")).toContainText("drawn.map:3");
  // An uploaded malformed map file: its name and line.
  await page.locator("#map-upload").setInputFiles({ name: "mine.map", mimeType: "text/plain", buffer: Buffer.from("start 10 10\ngoal 90 90\nobstacle 40 40 60 40 50 60\nobstacle 7\n") });
  await expect(page.locator("#map-error")).toContainText("mine.map:4");

  await page.click('[data-demo="pso"]');
  // The map's error stays with the map's demo.
  await expect(page.locator("#map-error")).toHaveText("");
  await page.evaluate(() => delete (window as unknown as { demoDone?: number }).demoDone);
  await page.click("#run");
  await ran(page);
  await expect(status(page)).toContainText("100 iterations: best");
  await expect(page.locator("#curve canvas")).toHaveCount(1);
  // The convergence curve exports as SVG (32-D and 2-D paths) and PNG.
  expectSvg(await download(page, "#curve-svg", info.outputPath("curve.svg")), "path", 2, ["#3d7bd9", "#d9453d"]);
  expectPng(await download(page, "#curve-png", info.outputPath("curve.png")), 300, 200);
  await page.screenshot({ path: info.outputPath("pso.png") });
});
