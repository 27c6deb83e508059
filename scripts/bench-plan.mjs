// The planning benchmark, printed (not asserted): the same cross plan (shipped gaits, 15 s
// primitives, up to 10 expansions, seed 0) natively (`cosmo plan`, rayon on every core) and in
// the browser (the page's planner, one pool worker per core), their times, and whether the trees
// are the same bit for bit. Needs dist/ built over the release core and the release CLI:
// `npm run bench:plan` builds both, then runs this. ITERATIONS (default 300) sets the budget.
import { chromium } from "@playwright/test";
import { spawn, execFileSync } from "node:child_process";
import { readFileSync, mkdtempSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const iterations = Number(process.env.ITERATIONS ?? 300);
const seed = Number(process.env.SEED ?? 0);
const PORT = 4191;
const server = spawn("node", ["scripts/static-server.mjs", "dist", "/", String(PORT)], { stdio: ["ignore", "pipe", "inherit"] });
await new Promise((r) => server.stdout.once("data", r));

const out = join(mkdtempSync(join(tmpdir(), "cosmo-plan-")), "native.json");
let t = performance.now();
execFileSync("target/release/cosmo", ["plan", "cross", "--iterations", String(iterations), "--seed", String(seed), "--json", "--out", out], { stdio: ["ignore", "ignore", "inherit"] });
const nativeS = (performance.now() - t) / 1000;
const native = JSON.parse(readFileSync(out, "utf8"));
console.log(`native plan (cross, ${iterations} iterations): ${nativeS.toFixed(2)} s (process), ${native.vertices.length} vertices, coverage ${native.coverage_percent.toFixed(2)} %`);

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"],
});
try {
  const page = await browser.newPage();
  let seconds = NaN;
  const finished = new Promise((resolve) =>
    page.on("console", (m) => {
      const line = m.text();
      console.log(`browser ${line}`);
      const s = /^plan \(cross.*\): ([\d.]+) s/.exec(line);
      if (s) seconds = Number(s[1]);
      if (line === "done" || line.startsWith("error")) resolve();
    }),
  );
  t = performance.now();
  await page.goto(`http://127.0.0.1:${PORT}/bench.html?plan=${iterations}&seed=${seed}`);
  await finished;
  const report = JSON.parse(await page.evaluate(() => window.planReport));
  const same = ["vertices", "edges", "stats", "coverage_percent", "cells"].every((k) => JSON.stringify(report[k]) === JSON.stringify(native[k]));
  console.log(`browser / native plan: ${(seconds / nativeS).toFixed(2)}x (target ≤ 1.3x); same tree bit for bit: ${same}`);
  console.log(`browser plan of ${iterations} iterations: ${seconds.toFixed(1)} s (target for 300: < 120 s)`);
} finally {
  await browser.close();
  server.kill();
}
