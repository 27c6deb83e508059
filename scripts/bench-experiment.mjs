// The shipped cross experiment in the browser, timed (a benchmark, printed): results.html runs
// robots/experiments/cross.experiment in its worker pool at the reduced budget of
// scripts/results.sh (docs/results.md), and the results are compared with the CLI's file of
// that budget, docs/results/cross.json. Needs dist/ built over the release core:
// `npm run bench:experiment` builds it, then runs this. EXPERIMENT=dog or s-shape for the others.
import { chromium } from "@playwright/test";
import { spawn } from "node:child_process";
import { cpSync, mkdtempSync, readFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const name = process.env.EXPERIMENT ?? "cross";
const PORT = 4192;
// Served from a copy: the run is long, and rebuilding dist/ meanwhile must not change it.
const copy = join(mkdtempSync(join(tmpdir(), "cosmo-dist-")), "dist");
cpSync("dist", copy, { recursive: true });
const server = spawn("node", ["scripts/static-server.mjs", copy, "/", String(PORT)], { stdio: ["ignore", "pipe", "inherit"] });
await new Promise((r) => server.stdout.once("data", r));
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"],
});
try {
  const page = await browser.newPage();
  await page.goto(`http://127.0.0.1:${PORT}/results.html?experiment=${name}`);
  await page.waitForFunction(() => document.querySelector("#exp-runs")?.value !== "");
  // scripts/results.sh's budget.
  const budget = { "#exp-runs": 3, "#exp-seconds": 5, "#exp-plan": 60, "#exp-expansions": 3, "#exp-learn": 5, "#exp-particles": 8, "#exp-rounds": 2 };
  for (const [id, v] of Object.entries(budget)) await page.fill(id, String(v));
  const t = performance.now();
  await page.click("#exp-run");
  let last = 0;
  for (;;) {
    const p = await page.evaluate(() => window.cosmoResults.progress());
    if (p.finished) break;
    if (p.done !== last) {
      last = p.done;
      console.log(`${((performance.now() - t) / 1000).toFixed(0)} s: ${p.done}/${p.units} units`);
    }
    await page.waitForTimeout(5000); // polling a long run: a benchmark, not a test
  }
  const s = (performance.now() - t) / 1000;
  const results = await page.evaluate(() => window.cosmoResults.results());
  const cli = readFileSync(`docs/results/${name}.json`, "utf8");
  console.log(`${name} experiment in the browser: ${s.toFixed(0)} s (${(s / 60).toFixed(1)} min); results equal docs/results/${name}.json byte for byte: ${results === cli}`);
} finally {
  await browser.close();
  server.kill();
}
