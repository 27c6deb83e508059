// A results file made by the CLI loads and plots; its CSV is the CLI's; a bad file says where.
import { expect, test } from "@playwright/test";
import { execFileSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { resolve } from "node:path";

const COSMO = process.env.COSMO_BIN ?? resolve(__dirname, "../../target/debug/cosmo");
const TINY = resolve(__dirname, "../../robots/experiments/tiny.experiment");

test("a CLI results file loads, plots as box plots, and exports", async ({ page }, info) => {
  const json = info.outputPath("tiny.json");
  const csv = info.outputPath("tiny.csv");
  execFileSync(COSMO, ["experiment", TINY, "--out", json, "--csv", csv], { stdio: "ignore" });
  const errors: string[] = [];
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  await page.goto("./results.html");
  await page.locator("#load").setInputFiles(json);
  await expect(page.locator("#status")).toContainText("snake: 2 cases, 4 runs, threshold 50.0 %");
  // Healthy first, then each case keeping (blue) and after detaching (red): 5 boxes.
  const svg = page.locator("#plot svg");
  await expect(svg).toContainText("healthy");
  await expect(svg).toContainText("threshold 50.0 %");
  await expect(svg.locator('rect[stroke="#1f77b4"][fill="none"]')).toHaveCount(1 + 2 + 1); // + legend
  await expect(svg.locator('rect[stroke="#d62728"][fill="none"]')).toHaveCount(2 + 1);
  await expect(page.locator("#table tr")).toHaveCount(1 + 4);
  await page.screenshot({ path: info.outputPath("results.png") });
  // The CSV is the CLI's, byte for byte; the SVG and PNG download.
  const [dl] = await Promise.all([page.waitForEvent("download"), page.click("#csv")]);
  const got = info.outputPath("got.csv");
  await dl.saveAs(got);
  expect(readFileSync(got, "utf8")).toBe(readFileSync(csv, "utf8"));
  const [svgDl] = await Promise.all([page.waitForEvent("download"), page.click("#svg")]);
  expect(svgDl.suggestedFilename()).toBe("tiny.svg");
  const [pngDl] = await Promise.all([page.waitForEvent("download"), page.click("#png")]);
  const png = info.outputPath("plot.png");
  await pngDl.saveAs(png);
  expect(readFileSync(png).subarray(1, 4).toString()).toBe("PNG");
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
