// The app in a real browser: it opens on the cross walking, switches robots, fails modules by
// clicking them, and shows a malformed robot file's error at its line.
import { expect, test, type Page } from "@playwright/test";
import { download, dropFile, expectPng, expectSvg } from "./download";

interface Frame { time: number; position: [number, number]; progress: number }
interface Cosmo { frame(): Frame | null; robot(): { name: string; modules: number; hingeStates: string[] } | null }
const cosmo = (page: Page) => page.evaluate(() => {
  const c = (window as unknown as { cosmo: Cosmo }).cosmo;
  return { frame: c.frame(), robot: c.robot() };
});

/** Console errors and uncaught exceptions of the page, collected as it runs. */
function watchErrors(page: Page): string[] {
  const errors: string[] = [];
  page.on("console", (m) => {
    if (m.type() === "error") errors.push(m.text());
  });
  page.on("pageerror", (e) => errors.push(e.message));
  return errors;
}

/** Wait until the page has drawn a frame of the simulation at least `t` seconds in. */
async function simulatedPast(page: Page, t: number) {
  await expect.poll(async () => (await cosmo(page)).frame?.time ?? 0, { timeout: 30_000 }).toBeGreaterThan(t);
  return (await cosmo(page)).frame!;
}

test("opening the link shows the cross walking forward, without console errors", async ({ page }, info) => {
  const errors = watchErrors(page);
  await page.goto("./");
  const first = await simulatedPast(page, 0.5);
  const later = await simulatedPast(page, first.time + 2);
  expect((await cosmo(page)).robot?.name).toBe("robots/cross.robot");
  const moved = Math.hypot(later.position[0] - first.position[0], later.position[1] - first.position[1]);
  expect(moved).toBeGreaterThan(0.01);
  expect(later.progress).toBeGreaterThan(first.progress);
  await page.screenshot({ path: info.outputPath("cross.png") });
  expect(errors).toEqual([]);
});

test("the hinge plot exports as SVG and PNG", async ({ page }, info) => {
  await page.goto("./");
  await simulatedPast(page, 1.5);
  expectSvg(await download(page, "#hinge-svg", info.outputPath("hinge.svg"), "cross-hinge-0.svg"), "path", 2, ["#3d7bd9", "#1d2330"]);
  expectPng(await download(page, "#hinge-png", info.outputPath("hinge.png"), "cross-hinge-0.png"), 200, 100);
});

test("the robot picker shows another shipped robot", async ({ page }, info) => {
  const errors = watchErrors(page);
  await page.goto("./");
  await simulatedPast(page, 0.2);
  await page.selectOption("#robot", "dog");
  await expect.poll(async () => (await cosmo(page)).robot?.name).toBe("robots/dog.robot");
  const dog = (await cosmo(page)).robot!;
  expect(dog.modules).toBeGreaterThan(5);
  await expect(page).toHaveURL(/robot=dog/);
  await page.screenshot({ path: info.outputPath("dog.png") });
  expect(errors).toEqual([]);
});

test("clicking a module fails it: its colour, pattern, words and the URL change", async ({ page }, info) => {
  await page.goto("./?robot=cross");
  await simulatedPast(page, 0.2);
  await page.locator("#pause").click();
  const hook = <T>(f: string, m: number) =>
    page.evaluate(([f, m]) => (window as unknown as Record<string, Record<string, (m: number) => unknown>>).cosmo[f](m as number), [f, m] as const) as Promise<T>;
  // Module 2, the front arm's tip.
  const healthy = await hook<number>("colour", 2);
  const at = (await hook<[number, number]>("screenPoint", 2))!;
  await page.mouse.click(at[0], at[1]);
  await expect(page).toHaveURL(/fail=2%3Afix/);
  await expect.poll(async () => (await cosmo(page)).robot?.hingeStates[2]).toBe("fixed");
  await expect.poll(() => hook<number>("colour", 2)).not.toBe(healthy);
  // The documented colours: blue healthy, red fix-joint (and amber free-joint below).
  expect(healthy).toBe(0x3d7bd9);
  expect(await hook<number>("colour", 2)).toBe(0xd9453d);
  expect(await hook<number>("colour", 0)).toBe(healthy); // the others stay as they were
  // Not by colour alone: the module list hatches a fix-joint and dots a free-joint, and says the
  // state in words, as does the label over the module in the view.
  const item = page.locator("#module-list button").nth(2);
  const pattern = () => item.evaluate((b) => { const c = getComputedStyle(b); return `${c.backgroundImage} ${c.borderLeftStyle}`; });
  await expect(item).toHaveText(/^2 f2: fix-joint$/);
  expect(await pattern()).toMatch(/^repeating-linear-gradient\(45deg.* solid$/);
  expect(await page.evaluate(() => (window as unknown as { cosmo: { labels(): string[] } }).cosmo.labels())).toContain("2 f2 · fix-joint");
  await expect(page.locator("#failures")).toContainText("module 2: fix-joint");
  await expect(page.locator("#space")).toContainText("835 with fix and free");
  await page.screenshot({ path: info.outputPath("fixed.png") });
  // A second click makes it free-joint, a third heals it.
  const again = (await hook<[number, number]>("screenPoint", 2))!;
  await page.mouse.click(again[0], again[1]);
  await expect(page).toHaveURL(/fail=2%3Afree/);
  await expect.poll(async () => (await cosmo(page)).robot?.hingeStates[2]).toBe("free");
  expect(await hook<number>("colour", 2)).toBe(0xe0a526);
  await expect(item).toHaveText(/^2 f2: free-joint$/);
  expect(await pattern()).toMatch(/^radial-gradient\(.* dashed$/);
  expect(await page.evaluate(() => (window as unknown as { cosmo: { labels(): string[] } }).cosmo.labels())).toContain("2 f2 · free-joint");
  const third = (await hook<[number, number]>("screenPoint", 2))!;
  await page.mouse.click(third[0], third[1]);
  await expect.poll(async () => (await cosmo(page)).robot?.hingeStates[2]).toBe("healthy");
  await expect(page).not.toHaveURL(/fail=/);
  expect(await hook<number>("colour", 2)).toBe(healthy);
  await expect(item).toHaveText(/^2 f2: healthy$/);
  expect(await pattern()).toBe("none solid");
});

test("a failure at a chosen second happens then, and the link restores it", async ({ page }) => {
  await page.goto("./?robot=cross&fail=4:free&at=10&primitive=left&seed=7");
  await expect(page.locator("#fail-at")).toHaveValue("10");
  await expect(page.locator("#seed")).toHaveValue("7");
  await expect(page.locator('#bar [data-primitive="left"]')).toHaveClass(/active/);
  // The failure is 10 s in (room for a loaded machine between the first frame and the pause:
  // a run with both cores busy reached 6.06 s). Paused at the first frame seen, the state
  // before it is read while the simulation stands still, instead of racing a loaded machine's
  // polls against simulated time; then it runs on past the failure.
  await simulatedPast(page, 0.1);
  await page.locator("#pause").click();
  await expect(page.locator("#pause")).toHaveText("run");
  const before = await cosmo(page);
  expect(before.frame!.time).toBeLessThan(10);
  expect(before.robot?.hingeStates[4]).toBe("healthy");
  await page.locator("#pause").click();
  await expect(page.locator("#pause")).toHaveText("pause");
  await simulatedPast(page, 10.2);
  await expect.poll(async () => (await cosmo(page)).robot?.hingeStates[4]).toBe("free");
  await expect(page).toHaveURL(/fail=4%3Afree/);
  await expect(page).toHaveURL(/at=10/);
});

test("a malformed robot file shows its error at its line, and the robot stays", async ({ page }) => {
  await page.goto("./");
  await simulatedPast(page, 0.2);
  await page.locator("#upload").setInputFiles({
    name: "broken.robot",
    mimeType: "text/plain",
    buffer: Buffer.from("name broken\nmodule a 0 0 pitch-y\nmodule b 1 0 sideways\n"),
  });
  await expect(page.locator("#editor-error")).toContainText("line 3");
  await expect(page.locator("#error")).toContainText("broken.robot:3");
  // The error is shown as text, and the cross keeps walking.
  expect(await page.locator("#error").innerHTML()).not.toContain("<");
  const before = (await cosmo(page)).frame!.time;
  await simulatedPast(page, before + 0.5);
  expect((await cosmo(page)).robot?.name).toBe("robots/cross.robot");
});

test("a robot file dropped on the page loads and runs", async ({ page }) => {
  await page.goto("./");
  await simulatedPast(page, 0.2);
  const text = "name dropped\nmodule a 0 0 0 pitch-y\nmodule b 1 0 0 pitch-y\nmodule c 2 0 0 pitch-y\ndock a b\ndock b c\n";
  // Dragging over the page marks the view as a drop target.
  await dropFile(page, "#view", "dropped.robot", text, "text/plain", () => expect(page.locator("body")).toHaveClass(/dragging/));
  await expect(page.locator("body")).not.toHaveClass(/dragging/);
  await expect.poll(async () => (await cosmo(page)).robot?.name).toBe("dropped.robot");
  expect((await cosmo(page)).robot?.modules).toBe(3);
  await expect(page.locator("#editor")).toHaveValue(text);
  // It runs: simulated time goes on for the dropped robot.
  const t = (await cosmo(page)).frame!.time;
  await simulatedPast(page, t + 0.3);
});

test("the grid editor and the text editor stay in sync and drive the robot", async ({ page }, info) => {
  await page.goto("./?robot=cross");
  await simulatedPast(page, 0.2);
  const cell = (x: number, y: number) => page.locator(`#grid .cell[data-x="${x}"][data-y="${y}"]`);
  await expect(cell(2, 0)).toHaveClass(/module/);
  // Add a module ahead of the front tip: the text gains its line and the robot its module.
  await cell(3, 0).click();
  await expect(page.locator("#editor")).toHaveValue(/module m9 3 0 pitch-y/);
  await expect.poll(async () => (await cosmo(page)).robot?.modules).toBe(10);
  await expect(cell(3, 0)).toHaveClass(/module/);
  await page.screenshot({ path: info.outputPath("grid-editor.png") });
  // Rotate its hinge (shift-click), then remove it.
  await cell(3, 0).click({ modifiers: ["Shift"] });
  await expect(page.locator("#editor")).toHaveValue(/module m9 3 0 pitch-x/);
  await cell(3, 0).click();
  await expect(page.locator("#editor")).not.toHaveValue(/m9/);
  await expect.poll(async () => (await cosmo(page)).robot?.modules).toBe(9);
  // Typing in the text editor redraws the grid; an error shows at its line and is not applied.
  const text = await page.locator("#editor").inputValue();
  await page.locator("#editor").fill(text + "\nmodule extra 0 5 pitch-y\n");
  await expect(page.locator("#editor-error")).toContainText("line");
  await expect(cell(0, 5)).toHaveClass(/module/);
  await expect(page.locator("#apply")).toBeDisabled();
  expect((await cosmo(page)).robot?.modules).toBe(9);
});

test("dist/ works from a plain static server under any path, with no console errors", async ({ page }) => {
  const errors = watchErrors(page);
  const requests: string[] = [];
  page.on("request", (r) => requests.push(r.url()));
  await page.goto("http://127.0.0.1:4174/courses/robots/cosmo/?robot=dog&embed=1");
  const first = await simulatedPast(page, 0.3);
  await simulatedPast(page, first.time + 0.5);
  expect((await cosmo(page)).robot?.name).toBe("robots/dog.robot");
  // The embedded view has no panels; every request stayed on the page's own origin and path.
  await expect(page.locator("#panel")).toBeHidden();
  expect(requests.every((u) => u.startsWith("http://127.0.0.1:4174/courses/robots/cosmo/"))).toBe(true);
  expect(errors).toEqual([]);
});

