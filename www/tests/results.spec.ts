// A results file made by the CLI loads and plots; its CSV is the CLI's; a bad file says where.
import { expect, test } from "@playwright/test";
import { execFileSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { resolve } from "node:path";
import { dropFile, expectPng } from "./download";

const COSMO = process.env.COSMO_BIN ?? resolve(__dirname, "../../target/debug/cosmo");
const TINY = resolve(__dirname, "../../robots/experiments/tiny.experiment");

test("a CLI results file loads, plots as box plots, and exports", async ({ page }, info) => {
  const json = info.outputPath("tiny.json");
  const csv = info.outputPath("tiny.csv");
  execFileSync(COSMO, ["experiment", TINY, "--out", json, "--csv", csv], { stdio: "ignore" });
  const errors: string[] = [];
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  await page.goto("./results.html");
  // Dropped on the page (the picker's path is the other tests').
  await dropFile(page, "body", "tiny.json", readFileSync(json, "utf8"), "application/json");
  await expect(page.locator("#status")).toContainText("snake: 2 cases, 4 runs, threshold 50 %");
  // Healthy first, then each case keeping (blue) and after detaching (red): 5 boxes.
  const svg = page.locator("#plot svg");
  await expect(svg).toContainText("healthy");
  await expect(svg).toContainText("threshold 50 %");
  await expect(svg.locator('rect[stroke="#1f77b4"][fill="none"]')).toHaveCount(1 + 2 + 1); // + legend
  await expect(svg.locator('rect[stroke="#d62728"][fill="none"]')).toHaveCount(2 + 1);
  await expect(page.locator("#table tr")).toHaveCount(1 + 2 + 4); // header, 2 healthy, 4 runs
  await expect(page.locator("#table tr").nth(1)).toContainText("healthy");
  await page.screenshot({ path: info.outputPath("results.png") });
  // The CSV is the CLI's, byte for byte; the SVG and PNG download.
  const [dl] = await Promise.all([page.waitForEvent("download"), page.click("#csv")]);
  const got = info.outputPath("got.csv");
  await dl.saveAs(got);
  expect(readFileSync(got, "utf8")).toBe(readFileSync(csv, "utf8"));
  const [svgDl] = await Promise.all([page.waitForEvent("download"), page.click("#svg")]);
  expect(svgDl.suggestedFilename()).toBe("tiny.svg");
  const svgFile = info.outputPath("plot.svg");
  await svgDl.saveAs(svgFile);
  // The SVG file is the plot: the same boxes of each colour, labels and threshold line.
  const inFile = await page.evaluate((t) => {
    const d = new DOMParser().parseFromString(t, "image/svg+xml");
    return {
      error: d.querySelector("parsererror") !== null,
      blue: d.querySelectorAll('rect[stroke="#1f77b4"][fill="none"]').length,
      red: d.querySelectorAll('rect[stroke="#d62728"][fill="none"]').length,
      text: d.documentElement.textContent,
    };
  }, readFileSync(svgFile, "utf8"));
  expect(inFile.error).toBe(false);
  expect([inFile.blue, inFile.red]).toEqual([1 + 2 + 1, 2 + 1]);
  expect(inFile.text).toContain("healthy");
  expect(inFile.text).toContain("threshold 50 %");
  const [pngDl] = await Promise.all([page.waitForEvent("download"), page.click("#png")]);
  const png = info.outputPath("plot.png");
  await pngDl.saveAs(png);
  expectPng(readFileSync(png), 400, 200);
  // The PNG is the plot drawn: decoded in the page, it has pixels of both box colours.
  const px = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement("canvas");
    [c.width, c.height] = [img.naturalWidth, img.naturalHeight];
    const g = c.getContext("2d")!;
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const near = (i: number, [r, gr, b]: number[]) => Math.abs(d[i] - r) + Math.abs(d[i + 1] - gr) + Math.abs(d[i + 2] - b) < 40 && d[i + 3] > 200;
    let blue = 0, red = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (near(i, [0x1f, 0x77, 0xb4])) blue++;
      if (near(i, [0xd6, 0x27, 0x28])) red++;
    }
    return { blue, red };
  }, readFileSync(png).toString("base64"));
  expect(px.blue).toBeGreaterThan(100);
  expect(px.red).toBeGreaterThan(100);
  expect(errors).toEqual([]);
});

test("a file that is not results, or was edited by hand, says so, with where", async ({ page }, info) => {
  await page.goto("./results.html");
  await page.locator("#load").setInputFiles({ name: "bad.json", mimeType: "application/json", buffer: Buffer.from('{"experiment": 3}') });
  await expect(page.locator("#error")).toContainText("bad.json: experiment: invalid type");
  await expect(page.locator("#error")).toContainText("line 1");
  // One number changed by hand, within its range: the unit's digest no longer matches.
  const json = info.outputPath("tiny.json");
  execFileSync(COSMO, ["experiment", TINY, "--out", json], { stdio: "ignore" });
  const r = JSON.parse(readFileSync(json, "utf8"));
  r.cases[1].runs[0].initial_percent += 1;
  await page.locator("#load").setInputFiles({ name: "edited.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(r)) });
  await expect(page.locator("#error")).toContainText("edited.json: case 'end-fix' run 0: digest");
});

/** What a shipped results file says, counted here from the file itself (not from the page). */
function counted(name: string) {
  type Run = { outcome: string; before_detaching_percent: number | null; after_detaching_percent: number | null };
  const r = JSON.parse(readFileSync(resolve(__dirname, `../../docs/results/${name}.json`), "utf8")) as {
    threshold_percent: number;
    healthy: unknown[];
    cases: { name: string; runs: Run[] }[];
  };
  const runs = r.cases.flatMap((c) => c.runs);
  const outcomes = (o: string) => runs.filter((x) => x.outcome === o).length;
  const median = (v: number[]) => {
    const s = [...v].sort((a, b) => a - b);
    return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
  };
  let [keep, detach, tie] = [0, 0, 0];
  for (const c of r.cases) {
    const before = median(c.runs.map((x) => x.before_detaching_percent ?? NaN));
    const after = median(c.runs.map((x) => x.after_detaching_percent ?? NaN));
    if (before > after) keep++;
    else if (after > before) detach++;
    else if (before === after) tie++;
  }
  return {
    cases: r.cases.length,
    runsPerCase: Math.max(...r.cases.map((c) => c.runs.length)),
    runs: runs.length,
    healthy: r.healthy.length,
    threshold: r.threshold_percent,
    healthyEnough: outcomes("healthy_enough"),
    relearning: outcomes("recovered_by_relearning"),
    detaching: outcomes("recovered_by_detaching"),
    not: outcomes("not_recovered"),
    keep,
    detach,
    tie,
    firstCase: r.cases[0].name,
  };
}

test("the page opens with the shipped findings, each with a caption made from its file", async ({ page }) => {
  const errors: string[] = [];
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  await page.goto("./results.html");
  const tabs = page.getByRole("tablist", { name: "shipped findings" }).getByRole("tab");
  await expect(tabs).toHaveText(["cross", "dog", "s-shape", "cross, thesis budget", "dog, thesis budget", "s-shape, thesis budget", "cross on the move", "dog on the move"]);
  // Nothing loaded or run: the cross's findings are there, plot, table and caption.
  await expect(page.getByRole("tab", { name: "cross", exact: true })).toHaveAttribute("aria-selected", "true");
  const caption = page.locator("#caption");
  // The numbers come from the files (counted above), so re-running an experiment changes the
  // expectations with the files, and a caption that drifts from its file fails.
  const cross = counted("cross");
  await expect(caption).toContainText(`${cross.cases} failure cases × ${cross.runsPerCase} runs, at the converged physics (steps of 1/200 s`);
  await expect(caption).toContainText(`the threshold, 2 points under the lowest, is ${cross.threshold} %`);
  await expect(caption).toContainText(
    `Of ${cross.runs} recoveries, ${cross.healthyEnough} were healthy enough as they were, ${cross.relearning} recovered by re-learning their gaits, ${cross.detaching} by detaching the broken modules, and ${cross.not} not at all`,
  );
  await expect(caption).toContainText(
    `beats detaching them (red) in ${cross.keep} of ${cross.cases} cases, detaching wins in ${cross.detach}, ${cross.tie} tie`,
  );
  await expect(page.locator("#plot svg")).toContainText(cross.firstCase);
  await expect(page.locator("#table tr")).toHaveCount(1 + cross.healthy + cross.runs);
  await page.getByRole("tab", { name: "dog", exact: true }).click();
  const dog = counted("dog");
  await expect(caption).toContainText(`${dog.cases} failure cases × ${dog.runsPerCase} runs, at the converged physics`);
  await expect(caption).toContainText(`the threshold, 2 points under the lowest, is ${dog.threshold} %`);
  await expect(caption).toContainText(`Of ${dog.runs} recoveries, ${dog.healthyEnough} were healthy enough as they were, ${dog.relearning} recovered by re-learning`);
  await expect(page.locator("#plot svg")).toContainText(dog.firstCase);
  await expect(page.locator("#table tr")).toHaveCount(1 + dog.healthy + dog.runs);
  await page.getByRole("tab", { name: "s-shape", exact: true }).click();
  const s = counted("s-shape");
  await expect(caption).toContainText(`${s.cases} failure cases × ${s.runsPerCase} runs`);
  await expect(page.locator("#status")).toContainText(`s-shape: ${s.cases} cases, ${s.runs} runs`);
  // A file from before the physics was recorded (the old findings, docs/results/old-physics):
  // its caption says it is not converged.
  await page.locator("#load").setInputFiles(resolve(__dirname, "../../docs/results/old-physics/cross.json"));
  await expect(caption).toContainText("old default physics (1/60 s × 9 × 1), which is not converged");
  // What its lack of a digest means for a visitor, in their words, not the file format's.
  await expect(page.locator("#status")).toContainText("an older file: this page cannot tell whether its numbers were edited by hand");
  await expect(page.locator("#status")).not.toContainText("digest");
  // The run-it-yourself default is the small first look, and the page says how long it takes.
  await expect(page.locator("#exp-name")).toHaveValue("first-look");
  await expect(page.locator("#run-hint")).toContainText("about a minute on two cores");
  await expect(page.locator("#exp-status")).toContainText("first-look.experiment: cross, 2 cases, 3 work units");
  expect(errors).toEqual([]);
});

test("healthy runs alone (cosmo experiment --healthy-only) read as the healthy robot's coverage, with no recovery claimed", async ({ page }, info) => {
  const json = info.outputPath("tiny-healthy.json");
  execFileSync(COSMO, ["experiment", TINY, "--healthy-only", "--out", json], { stdio: "ignore" });
  const file = JSON.parse(readFileSync(json, "utf8")) as { healthy: { coverage_percent: number }[]; threshold_percent: number };
  await page.goto("./results.html");
  await page.locator("#load").setInputFiles(json);
  const caption = page.locator("#caption");
  await expect(caption).toContainText("The healthy robot alone, 2 runs (no failure case), at the converged physics");
  await expect(caption).toContainText("a reduced planning budget (2 plan iterations, at most 2 expansions, 1 s primitives)");
  await expect(caption).toContainText(`plans cover ${file.healthy.map((h) => `${Number(h.coverage_percent.toFixed(2))} %`).join(", ")}`);
  await expect(caption).toContainText(`is ${Number(file.threshold_percent.toFixed(2))} %`);
  await expect(caption).not.toContainText("recover");
  await expect(caption).not.toContainText("detaching");
  await expect(page.locator("#status")).toContainText("snake: 0 cases, 0 runs");
  await expect(page.locator("#plot svg")).toContainText("healthy");
});

// The thesis-budget tabs: each robot's healthy file at 300 × 10 × 15 s (docs/results/thesis).
for (const robot of ["cross", "dog", "s-shape"]) {
  test(`the ${robot}'s thesis-budget tab is its 10 healthy plans of 300 × 10 × 15 s, its caption from the file`, async ({ page }) => {
    const file = JSON.parse(readFileSync(resolve(__dirname, `../../docs/results/thesis/${robot}-healthy.json`), "utf8")) as {
      healthy: { coverage_percent: number }[];
      threshold_percent: number;
      physics: { dt_s: number; solver_iterations: number; pgs_iterations: number };
    };
    const v = file.healthy.map((h) => h.coverage_percent).sort((a, b) => a - b);
    expect(v).toHaveLength(10);
    const pct = (x: number) => `${Number(x.toFixed(2))} %`;
    const median = (v[4] + v[5]) / 2;
    await page.goto("./results.html");
    await page.getByRole("tab", { name: `${robot}, thesis budget` }).click();
    const caption = page.locator("#caption");
    const p = file.physics;
    await expect(caption).toContainText(
      `The healthy robot alone, 10 runs (no failure case), at the converged physics (steps of 1/${Math.round(1 / p.dt_s)} s, ${p.solver_iterations} solver iterations × ${p.pgs_iterations} passes); the thesis's planning budget (300 plan iterations, at most 10 expansions, 15 s primitives)`,
    );
    await expect(caption).toContainText(`plans cover ${pct(v[0])} to ${pct(v[9])} (median ${pct(median)})`);
    await expect(caption).toContainText(`the threshold, 2 points under the lowest, is ${pct(file.threshold_percent)}`);
    await expect(page.locator("#status")).toContainText(`${robot}: 0 cases, 0 runs, threshold ${pct(file.threshold_percent)}`);
    await expect(page.locator("#table tr")).toHaveCount(1 + 10);
    // Its plot is of healthy runs, with the threshold as the file gives it.
    const plot = page.locator("#plot svg");
    await expect(plot).toContainText("healthy runs");
    await expect(plot).toContainText(`threshold ${pct(file.threshold_percent)}`);
    await expect(plot).not.toContainText("detaching");
  });
}

test("a file loaded while the findings are still coming is what stays shown", async ({ page }, info) => {
  const json = info.outputPath("tiny.json");
  execFileSync(COSMO, ["experiment", TINY, "--out", json], { stdio: "ignore" });
  // The shipped file is held back until the loaded one is shown.
  let release = () => {};
  const held = new Promise<void>((r) => (release = r));
  await page.route(/cross-.*\.json$/, async (route) => {
    await held;
    await route.continue();
  });
  await page.goto("./results.html");
  await page.locator("#load").setInputFiles(json);
  await expect(page.locator("#status")).toContainText("snake: 2 cases");
  await expect(page.locator("#caption")).toContainText("tiny.json");
  const arrived = page.waitForResponse(/cross-.*\.json$/);
  release();
  await arrived;
  await expect(page.locator("#caption")).toContainText("tiny.json");
  await expect(page.locator("#status")).toContainText("snake: 2 cases");
  await expect(page.getByRole("tab", { name: "cross", exact: true })).toHaveAttribute("aria-selected", "false");
});

for (const width of [1400, 390]) {
  test(`the cross's 15 box plots fit the page at ${width} px, in type that reads`, async ({ page }) => {
    await page.setViewportSize({ width, height: 900 });
    await page.goto("./results.html");
    // The cross's tab shows on load (clicking it again would draw the plot a second time,
    // and the one measured below could be replaced while it is measured).
    await expect(page.getByRole("tab", { name: "cross", exact: true })).toHaveAttribute("aria-selected", "true");
    const svg = page.locator("#plot svg");
    await expect(svg).toContainText("three-inner-free");
    const box = (await svg.boundingBox())!;
    const host = (await page.locator("#plot").boundingBox())!;
    expect(box.x + box.width).toBeLessThanOrEqual(host.x + host.width + 0.5);
    expect(box.x + box.width).toBeLessThanOrEqual(width);
    // Scaled, not cut: the whole drawing is inside its box (the threshold label at the right end).
    const label = (await svg.locator("text", { hasText: /^threshold/ }).boundingBox())!;
    expect(label.x + label.width).toBeLessThanOrEqual(box.x + box.width + 0.5);
    // Its type reads at this width (a wide plot shrunk to a phone had 4 px labels), and the page
    // does not pan sideways: the table scrolls in its own box.
    const heights = await svg.locator("text").evaluateAll((ts) => ts.map((t) => t.getBoundingClientRect().height));
    expect(Math.min(...heights)).toBeGreaterThanOrEqual(11);
    await expect(page.locator("#table tr")).not.toHaveCount(0);
    expect(await page.evaluate(() => document.scrollingElement!.scrollWidth)).toBeLessThanOrEqual(width);
  });
}

// The route studies' tabs (method §11.5): each one's caption, plot and table are its file's
// (docs/results/route/study-ROBOT.json, `cosmo route-summary --out` of the shards).
for (const robot of ["cross", "dog"]) test(`the ${robot}'s route study tab shows every route of its file, per goal and mode`, async ({ page }) => {
  type Mode = "healthy" | "recover" | "carry_on";
  const m = JSON.parse(readFileSync(resolve(__dirname, `../../docs/results/route/study-${robot}.json`), "utf8")) as {
    results: { case: { mode: Mode; failure: string }; reached: boolean }[];
    goals: { goal: [number, number]; modes: { mode: Mode; routes: number; reached: number }[] }[];
  };
  const errors: string[] = [];
  page.on("console", (x) => x.type() === "error" && errors.push(x.text()));
  await page.goto("./results.html");
  await page.getByRole("tab", { name: `${robot} on the move` }).click();
  await expect(page.getByRole("tab", { name: `${robot} on the move` })).toHaveAttribute("aria-selected", "true");
  const caption = page.locator("#caption");
  await expect(caption).toContainText(`${m.results.length} routes of the ${robot}: for each of 18 single failures`);
  for (const g of m.goals) {
    const of = (mode: Mode) => g.modes.find((x) => x.mode === mode)!;
    await expect(caption).toContainText(`To (${g.goal[0]}, ${g.goal[1]}): healthy ${of("healthy").reached} of 1`);
    await expect(caption).toContainText(`recovering on the move ${of("recover").reached} of ${of("recover").routes}`);
    await expect(caption).toContainText(`carrying on ${of("carry_on").reached} of ${of("carry_on").routes}`);
  }
  // A mark per broken route: a dot where it got there, a cross where it did not.
  const broken = m.results.filter((r) => r.case.mode !== "healthy");
  const svg = page.locator("#plot svg");
  await expect(svg.locator("circle.reached")).toHaveCount(broken.filter((r) => r.reached).length);
  await expect(svg.locator("path.not-reached")).toHaveCount(broken.filter((r) => !r.reached).length);
  await expect(svg).toContainText("8:free");
  await expect(page.locator("#table tr")).toHaveCount(1 + m.results.length);
  await expect(page.locator("#status")).toHaveText(`${robot}: ${m.results.length} routes to ${m.goals.length} goals`);
  // The words on coverage and box plots are the experiments', not shown with a route study.
  await expect(page.locator("#coverage-def")).toBeHidden();
  await expect(page.locator("#box-hint")).toBeHidden();
  // The other tabs still show their experiments after it, with those words again.
  await page.getByRole("tab", { name: "s-shape", exact: true }).click();
  await expect(page.locator("#status")).toContainText("s-shape:");
  await expect(page.locator("#coverage-def")).toBeVisible();
  await expect(page.locator("#box-hint")).toBeVisible();
  // At a phone's width the plot fits and its type reads.
  await page.setViewportSize({ width: 390, height: 900 });
  await page.getByRole("tab", { name: `${robot} on the move` }).click();
  await expect(svg).toContainText("8:free");
  const box = (await svg.boundingBox())!;
  expect(box.x + box.width).toBeLessThanOrEqual(390);
  const heights = await svg.locator("text").evaluateAll((ts) => ts.map((t) => t.getBoundingClientRect().height));
  expect(Math.min(...heights)).toBeGreaterThanOrEqual(11);
  expect(errors).toEqual([]);
});
