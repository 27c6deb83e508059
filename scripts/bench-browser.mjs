// Browser benchmarks, printed (not asserted): one fitness evaluation in the browser against the
// native CLI, learning on 1 and 2 workers, the page's frame rate while learning, the time to a
// live page, and the wasm file's gzipped size. Needs dist/ built over the release core and the
// release CLI: `npm run bench:browser` builds both, then runs this.
import { chromium } from "@playwright/test";
import { spawn, execFileSync } from "node:child_process";
import { readFileSync, readdirSync } from "node:fs";
import { gzipSync } from "node:zlib";

const PORT = 4190;
const base = `http://127.0.0.1:${PORT}/`;
const server = spawn("node", ["scripts/static-server.mjs", "dist", "/", String(PORT)], { stdio: ["ignore", "pipe", "inherit"] });
await new Promise((r) => server.stdout.once("data", r));

// Two builds: the one the page opens with (the smaller) and the full one planning loads.
const wasm = readdirSync("dist/assets").filter((f) => f.endsWith(".wasm")).map((f) => readFileSync(`dist/assets/${f}`)).sort((a, b) => a.length - b.length);
for (const [i, bytes] of wasm.entries())
  console.log(`wasm (${i === 0 ? "the page opens with" : "full, loaded to plan"}): ${(bytes.length / 1e6).toFixed(2)} MB, ${(gzipSync(bytes, { level: 9 }).length / 1e6).toFixed(3)} MB gzipped${i === 0 ? " (target ≤ 1 MB)" : ""}`);

const native = JSON.parse(execFileSync("target/release/cosmo", ["bench", "cross", "--repeats", "15", "--json"], { encoding: "utf8" }));
console.log(`native evaluation (cross, 15 s): median ${native.median_ms_per_evaluation.toFixed(1)} ms`);

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-gpu-compositing", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"],
});
try {
  // Evaluations and learning throughput (bench.html).
  const page = await browser.newPage();
  const lines = [];
  const finished = new Promise((resolve) =>
    page.on("console", (m) => {
      const t = m.text();
      lines.push(t);
      console.log(`browser ${t}`);
      if (t === "done" || t.startsWith("error")) resolve();
    }),
  );
  await page.goto(`${base}bench.html?iterations=${process.env.BENCH_ITERATIONS ?? 4}&repeats=15`);
  await finished;
  const evalLine = lines.find((l) => l.startsWith("evaluation"));
  const ms = Number(/median ([\d.]+) ms/.exec(evalLine)[1]);
  console.log(`browser / native evaluation: ${(ms / native.median_ms_per_evaluation).toFixed(2)}x (target ≤ 1.3x)`);
  await page.close();

  // The app: time to the first simulated frame, and frames per second idle and while learning.
  const app = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  await app.goto(base);
  await app.waitForFunction(() => window.cosmo?.firstFrameAt() != null);
  const live = await app.evaluate(() => window.cosmo.firstFrameAt());
  console.log(`page live (first simulated frame drawn): ${live.toFixed(0)} ms after navigation (target < 2000 ms)`);
  const sample = async (seconds) => {
    const v = [];
    for (let i = 0; i < seconds; i++) {
      await app.waitForTimeout(1000); // sampling a rate over wall time: a benchmark, not a test
      v.push(await app.evaluate(() => window.cosmo.fps()));
    }
    return v.sort((a, b) => a - b);
  };
  const idle = await sample(8);
  console.log(`frame rate idle: median ${idle[idle.length >> 1].toFixed(0)} fps, last ${idle.at(-1).toFixed(0)}; quality step ${await app.evaluate(() => window.cosmo.quality())} of 0-2 (a software rasteriser starts and stays at 0)`);
  await app.fill("#particles", "20");
  await app.fill("#iterations", "3");
  await app.click("#learn-run");
  const busy = await sample(6);
  console.log(`frame rate while learning: median ${busy[busy.length >> 1].toFixed(0)} fps, min ${busy[0].toFixed(0)} (target 60); quality step ${await app.evaluate(() => window.cosmo.quality())} of 0-2`);
  if (await app.isEnabled("#learn-cancel")) await app.click("#learn-cancel");
} finally {
  await browser.close();
  server.kill();
}
