// Planning in the browser: the RRT on the page, the primitives of each expansion in the worker
// pool. A small plan draws its tree and coverage and is the tree `cosmo plan` grows, bit for
// bit; a goal lights a path and the robot replays it to the vertex's exact state; a worker killed
// mid-plan changes nothing.
import { expect, test, type Page } from "@playwright/test";
import { execFileSync } from "node:child_process";
import { resolve } from "node:path";
import { readFileSync, writeFileSync } from "node:fs";
import { download, expectPng, expectSvg } from "./download";

const COSMO = process.env.COSMO_BIN ?? resolve(__dirname, "../../target/debug/cosmo");

const hook = <T>(page: Page, f: string, ...args: number[]) =>
  page.evaluate(([f, args]) => (window as unknown as Record<string, Record<string, (...a: number[]) => unknown>>).cosmo[f as string](...(args as number[])), [f, args] as const) as Promise<T>;

/** The plan `cosmo plan` makes with these options, as JSON. */
function native(out: string, args: string[]): Record<string, unknown> {
  execFileSync(COSMO, ["plan", "cross", ...args, "--json", "--out", out], { stdio: ["ignore", "pipe", "pipe"] });
  return JSON.parse(readFileSync(out, "utf8"));
}

async function plan(page: Page, iterations: number, expansions: number, seconds: number, seed: number) {
  await page.goto("./?robot=cross");
  await expect.poll(() => hook(page, "robot")).not.toBeNull();
  await page.fill("#plan-iterations", String(iterations));
  await page.fill("#plan-expansions", String(expansions));
  await page.fill("#plan-seconds", String(seconds));
  await page.fill("#plan-seed", String(seed));
}

const ARGS = ["--iterations", "6", "--max-expansions", "2", "--seconds", "2", "--seed", "3"];

function sameTree(browser: Record<string, unknown>, cli: Record<string, unknown>) {
  for (const k of ["vertices", "edges", "stats", "status", "coverage_percent", "cells", "area", "primitives", "rrt", "primitive_seconds"])
    expect(browser[k], k).toEqual(cli[k]);
}

test("a plan draws its tree and coverage, the tree cosmo plan grows", async ({ page }, info) => {
  const errors: string[] = [];
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  await plan(page, 6, 2, 2, 3);
  await page.locator("#plan-run").click();
  await expect(page.locator("#plan-status")).toContainText("done: 6/6 iterations", { timeout: 90_000 });
  await expect(page.locator("#plan-status")).toContainText(/coverage \d+\.\d\d %/);
  const p = await hook<{ vertices: number; coverage: number }>(page, "plan");
  expect(p.vertices).toBeGreaterThan(6);
  expect(p.coverage).toBeGreaterThan(0);
  const browser = JSON.parse((await hook<string>(page, "planReport"))!);
  sameTree(browser, native(info.outputPath("native.json"), ARGS));
  // The top view drew cells and edges: some of its pixels are neither white nor the grid.
  const coloured = await page.evaluate(() => {
    const c = document.querySelector<HTMLCanvasElement>("#topview canvas")!;
    const d = c.getContext("2d")!.getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && Math.abs(d[i] - d[i + 2]) > 40) n++;
    return n;
  });
  expect(coloured).toBeGreaterThan(50);
  // Its type shows at the pages' 11 px floor or more, though the canvas is scaled to the panel.
  expect(await hook<number>(page, "topViewFontPx")).toBeGreaterThanOrEqual(11);
  // The top view exports as SVG (cells and edges) and PNG; the plan as the CLI's JSON.
  expectSvg(await download(page, "#plan-svg", info.outputPath("top.svg"), "cross-plan.svg"), "line", p.vertices - 1);
  expectPng(await download(page, "#plan-png", info.outputPath("top.png"), "cross-plan.png"), 400, 400);
  const json = JSON.parse((await download(page, "#plan-json", info.outputPath("plan.json"), "cross-plan.json")).toString("utf8"));
  sameTree(json, browser);
  // The downloaded plan is a plan file: `cosmo replay` replays it to its last vertex's state.
  const last = json.vertices[json.vertices.length - 1];
  const replayed = JSON.parse(execFileSync(COSMO, ["replay", info.outputPath("plan.json"), "--goal", `${last.x},${last.y}`, "--json"], { encoding: "utf8" }));
  expect(replayed.vertex).toBe(json.vertices.length - 1);
  expect(replayed.same_state).toBe(true);
  await page.screenshot({ path: info.outputPath("plan.png") });
  expect(errors).toEqual([]);
});

test("a goal lights the path and the robot replays it to the vertex's state", async ({ page }, info) => {
  await plan(page, 5, 3, 2, 8);
  await page.locator("#plan-run").click();
  await expect(page.locator("#plan-status")).toContainText("done:", { timeout: 90_000 });
  const report = JSON.parse((await hook<string>(page, "planReport"))!);
  // The vertex farthest from the root, as the goal, clicked in the top view.
  const vs = report.vertices as { x: number; y: number }[];
  const far = vs.reduce((b, v) => (Math.hypot(v.x - vs[0].x, v.y - vs[0].y) > Math.hypot(b.x - vs[0].x, b.y - vs[0].y) ? v : b));
  const at = (await hook<[number, number]>(page, "topViewPoint", far.x, far.y))!;
  await page.mouse.click(at[0], at[1]);
  await expect(page.locator("#plan-path")).toContainText("path:");
  const path = (await hook<{ primitives: string[]; vertices: number[] }>(page, "planPath"))!;
  expect(path.primitives.length).toBeGreaterThan(0);
  expect(path.vertices.length).toBe(path.primitives.length + 1);
  await expect(page.locator("#plan-path")).toContainText("bit for bit", { timeout: 30_000 });
  const replay = (await hook<{ frames: number; matches: boolean }>(page, "replay"))!;
  expect(replay.matches).toBe(true);
  // A frame every 1/30 s (in whole steps of the plan's physics) of each 2 s primitive, plus the start.
  const dt = report.physics.dt_s as number;
  expect(replay.frames).toBe(1 + path.primitives.length * Math.ceil(Math.round(2 / dt) / Math.max(1, Math.round(1 / 30 / dt))));
  await expect(page.locator("#replay-bar")).toBeVisible();
  // Scrubbing the timeline moves the robot drawn: from the root to the far vertex.
  await hook(page, "seekReplay", 0);
  const start = await hook<[number, number]>(page, "drawnCentre");
  await hook(page, "seekReplay", replay.frames - 1);
  const end = await hook<[number, number]>(page, "drawnCentre");
  expect(Math.hypot(end[0] - start[0], end[1] - start[1])).toBeGreaterThan(0.3);
  // The drawn centre (halves' mean) ends near the vertex (centre of mass).
  expect(Math.hypot(end[0] - far.x, end[1] - far.y)).toBeLessThan(1.5);
  await page.screenshot({ path: info.outputPath("replay.png") });
  // A child of the root as the goal: a path of one primitive, said in the singular.
  const child = (report.vertices as { x: number; y: number; parent: number }[]).findIndex((v, i) => i > 0 && v.parent === 0);
  const c = (await hook<[number, number]>(page, "topViewPoint", vs[child].x, vs[child].y))!;
  await page.mouse.click(c[0], c[1]);
  await expect(page.locator("#plan-path")).toContainText(`path: 1 primitive (`);
  await expect(page.locator("#plan-path")).toContainText("bit for bit", { timeout: 30_000 });
  // A click on the ground in 3D sets a goal too: a point off the robot (the cross spans 2 units
  // from its centre along x and y, so the diagonal 3.5 units out is bare ground). The live robot
  // walks and the camera follows it, so it is paused first: the point under the click is then
  // the point asked for, and the robot is not walking onto it (a slow machine once clicked the
  // robot itself, and no goal was set).
  await page.locator("#replay-live").click();
  await expect(page.locator("#replay-bar")).toBeHidden();
  await page.locator("#pause").click();
  await expect(page.locator("#pause")).toHaveText("run");
  const here = (await hook<[number, number]>(page, "drawnCentre"))!;
  const goal = [here[0] + 3.5, here[1] - 3.5];
  const g = await hook<[number, number]>(page, "groundPoint", goal[0], goal[1]);
  // What the click itself says, not what the replay before it left: the text is emptied first,
  // and must name the vertex nearest the clicked point.
  await page.locator("#plan-path").evaluate((e) => (e.textContent = ""));
  await page.mouse.click(g[0], g[1]);
  const nearest = vs.reduce((best, v, i) => (Math.hypot(v.x - goal[0], v.y - goal[1]) < Math.hypot(vs[best].x - goal[0], vs[best].y - goal[1]) ? i : best), 0);
  await expect(page.locator("#plan-path")).toContainText(
    nearest === 0 ? "the root is the vertex nearest the goal" : `to vertex ${nearest},`,
  );
});

test("cancel stops a plan: its tree is cosmo plan's tree of the iterations it finished, and at most the first moves of the next", async ({ page }, info) => {
  await plan(page, 200, 2, 2, 3);
  await page.locator("#plan-run").click();
  // At least three iterations in (the status can step over any one of them between two looks).
  await expect
    .poll(async () => Number(/iteration (\d+)\/200/.exec(await page.locator("#plan-status").innerText())?.[1] ?? 0), {
      timeout: 60_000,
    })
    .toBeGreaterThanOrEqual(3);
  // A module clicked while the plan runs stays as it is, and the page says why.
  await page.locator('#module-list button[data-module="4"]').click();
  await expect(page.locator("#error")).toContainText("module 4 stays as it is while the plan runs");
  await expect(page.locator('#module-list button[data-module="4"]')).toHaveAccessibleName(/: healthy$/);
  await expect(page).not.toHaveURL(/fail=/);
  await page.locator("#plan-cancel").click();
  await expect(page.locator("#plan-status")).toContainText("cancelled at");
  await expect(page.locator("#plan-run")).toBeEnabled();
  const k = Number((await page.locator("#plan-status").textContent())!.match(/cancelled at (\d+)\/200 iterations/)![1]);
  expect(k).toBeGreaterThanOrEqual(3);
  expect(k).toBeLessThan(200);
  // Cancelling takes effect between iterations or between the moves of one: the tree holds the
  // k finished iterations' vertices, as `cosmo plan --iterations k` grows them, and then at most
  // a prefix of what iteration k + 1 adds.
  const browser = JSON.parse((await hook<string>(page, "planReport"))!);
  const args = (n: number) => ["--iterations", String(n), "--max-expansions", "2", "--seconds", "2", "--seed", "3"];
  const done = native(info.outputPath("k.json"), args(k));
  const next = native(info.outputPath("k1.json"), args(k + 1));
  const vs = browser.vertices as unknown[];
  const [a, b] = [done.vertices as unknown[], next.vertices as unknown[]];
  expect(vs.length).toBeGreaterThanOrEqual(a.length);
  expect(vs.length).toBeLessThanOrEqual(b.length);
  expect(vs.slice(0, a.length)).toEqual(a);
  expect(vs).toEqual(b.slice(0, vs.length));
  expect(browser.edges).toEqual((next.edges as unknown[]).slice(0, vs.length - 1));
});

test("a worker killed mid-plan is replaced and the tree does not change", async ({ page }, info) => {
  await plan(page, 6, 2, 2, 3);
  await page.evaluate(() => (window as unknown as { cosmo: { crashWorkerAtTask(n: number): void } }).cosmo.crashWorkerAtTask(7));
  await page.locator("#plan-run").click();
  await expect(page.locator("#plan-status")).toContainText("done: 6/6 iterations", { timeout: 90_000 });
  await expect(page.locator("#plan-status")).toContainText("1 worker restart");
  const browser = JSON.parse((await hook<string>(page, "planReport"))!);
  sameTree(browser, native(info.outputPath("native.json"), ARGS));
});

test("a gait file learned at other physics plans at that physics, the tree cosmo plan grows from it", async ({ page }, info) => {
  // The shipped cross gaits, recorded as learned at 1/100 s with 6 solver iterations and 2 PGS
  // passes (as node/test does): the page must plan at the file's physics, as the CLI does.
  const file = JSON.parse(readFileSync(resolve(__dirname, "../../robots/gaits/cross.json"), "utf8"));
  const shipped = native(info.outputPath("shipped.json"), ARGS);
  file.learning.physics = { ...(shipped.physics as object), dt_s: 0.01, solver_iterations: 6, pgs_iterations: 2 };
  file.learning.dt_s = 0.01;
  file.learning.solver_iterations = 6;
  const gaitPath = info.outputPath("cross-other-physics.json");
  writeFileSync(gaitPath, JSON.stringify(file));
  await plan(page, 6, 2, 2, 3);
  await page.locator("#gait-upload").setInputFiles(gaitPath);
  await expect(page.locator("#gait-source")).toContainText("uploaded cross-other-physics.json");
  await page.locator("#plan-run").click();
  await expect(page.locator("#plan-status")).toContainText("done: 6/6 iterations", { timeout: 90_000 });
  const browser = JSON.parse((await hook<string>(page, "planReport"))!);
  const cli = native(info.outputPath("native.json"), [...ARGS, "--gait", gaitPath]);
  expect(browser.physics).toEqual(file.learning.physics);
  sameTree(browser, cli);
  // At the shipped gaits' own physics the tree is another: the file's physics planned it.
  expect(browser.vertices).not.toEqual(shipped.vertices);
});
