// Someone else's page loads the core from the npm package: a course page at another origin
// imports `cosmo-lab/web` from the packed tarball (target/package, written by
// scripts/pack-node.sh before the browser tests), lets it fetch its WebAssembly, and simulates
// the cross, bit for bit as the native CLI, under a policy that allows WebAssembly and nothing
// else.
import { expect, test } from "@playwright/test";
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";

const root = path.resolve(__dirname, "../..");
const COSMO = process.env.COSMO_BIN ?? path.join(root, "target/debug/cosmo");

test("a page of another origin imports cosmo-lab/web from the package and simulates", async ({ page }) => {
  const manifest = JSON.parse(fs.readFileSync(path.join(root, "node/package.json"), "utf8"));
  const tarball = path.join(root, "target/package", `${manifest.name}-${manifest.version}.tgz`);
  expect(fs.existsSync(tarball), `${tarball}: run bash scripts/pack-node.sh dev first`).toBe(true);
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "cosmo-web-package-"));
  execFileSync("tar", ["xzf", tarball, "-C", dir]);
  const course = "https://course.example.edu";
  const html = `<!doctype html>
<meta http-equiv="Content-Security-Policy" content="default-src 'self'; script-src 'self' 'wasm-unsafe-eval'">
<title>Robotics 101</title>
<p id="out">loading</p>
<script type="module" src="/lesson.js"></script>`;
  const lesson = `import init, { shippedRobotText, simulateJson } from "/node_modules/cosmo-lab/web/cosmo.js";
await init();
const r = JSON.parse(simulateJson(shippedRobotText("cross"), "cross.robot", { seconds: 1, failures: "3:free" }));
document.getElementById("out").textContent = r.trajectory_hash + " " + r.progress;`;
  const types: Record<string, string> = { ".js": "text/javascript", ".wasm": "application/wasm", ".json": "application/json" };
  const served: string[] = [];
  await page.route(`${course}/**`, async (route) => {
    const url = new URL(route.request().url());
    served.push(url.pathname);
    if (url.pathname === "/") return route.fulfill({ contentType: "text/html", body: html });
    if (url.pathname === "/lesson.js") return route.fulfill({ contentType: "text/javascript", body: lesson });
    const prefix = "/node_modules/cosmo-lab/";
    if (!url.pathname.startsWith(prefix)) return route.fulfill({ status: 404, body: "" });
    const file = path.join(dir, "package", url.pathname.slice(prefix.length));
    if (!fs.existsSync(file)) return route.fulfill({ status: 404, body: "" });
    return route.fulfill({ contentType: types[path.extname(file)] ?? "application/octet-stream", body: fs.readFileSync(file) });
  });
  const errors: string[] = [];
  page.on("pageerror", (e) => errors.push(e.message));
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  await page.goto(`${course}/`);
  await expect(page.locator("#out")).not.toHaveText("loading");
  const native = JSON.parse(execFileSync(COSMO, ["simulate", "cross", "--seconds", "1", "--fail", "3:free", "--json"], { encoding: "utf8" }));
  await expect(page.locator("#out")).toHaveText(`${native.trajectory_hash} ${native.progress}`);
  expect(errors).toEqual([]);
  // The module fetched its WebAssembly from beside itself.
  expect(served).toContain("/node_modules/cosmo-lab/web/cosmo_bg.wasm");
  fs.rmSync(dir, { recursive: true, force: true });
});
