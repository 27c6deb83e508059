// Small defects a first visit found (issue "the first visit"), each checked where it showed:
// a test here fails without its fix.
import { expect, test, type Page } from "@playwright/test";
import { spawnSync } from "node:child_process";
import { resolve } from "node:path";
import { cosmo, live, timeWentBack, watchTime } from "./live";

const COSMO = process.env.COSMO_BIN ?? resolve(__dirname, "../../target/debug/cosmo");

test("arrow keys skip the primitives a robot does not have", async ({ page }) => {
  await live(page, "./?robot=caterpillar");
  await expect(page.locator('#bar [data-primitive="left"]')).toBeDisabled();
  await page.locator("#view canvas").focus();
  await page.keyboard.press("ArrowLeft");
  expect(page.url()).not.toContain("primitive=left");
  await page.keyboard.press("ArrowDown");
  // Backward is chosen; left was not (no error, and the URL never says left).
  await expect(page).toHaveURL(/primitive=backward/);
  await expect(page.locator("#error")).toBeHidden();
  await expect(page.locator('#bar [data-primitive="backward"]')).toHaveClass(/active/);
});

test("the hinge plot watches module 0 from the first load", async ({ page }) => {
  await live(page, "./?robot=cross");
  await expect(page.locator("#hinge-module")).toHaveValue("0");
});

test("a module the robot file cannot dock is marked in the grid, its error beside it", async ({ page }) => {
  await live(page, "./?robot=cross");
  const text = await page.locator("#editor").inputValue();
  await page.locator("#editor").fill(text + "\nmodule extra 0 5 pitch-y\n");
  const cell = page.locator('#grid .cell[data-x="0"][data-y="5"]');
  await expect(cell).toHaveClass(/invalid/);
  await expect(cell).toHaveAttribute("title", /extra: .*disconnected/);
  // The error sits right under the grid, not below the whole file.
  const grid = (await page.locator("#grid").boundingBox())!;
  const error = (await page.locator("#editor-error").boundingBox())!;
  expect(error.y - (grid.y + grid.height)).toBeLessThan(30);
  await expect(page.locator('#grid .cell[data-x="2"][data-y="0"]')).not.toHaveClass(/invalid/);
});

test("an out-of-range field is named with the reason, and nothing runs", async ({ page }) => {
  await live(page, "./?robot=snake");
  await page.fill("#particles", "-5");
  await page.locator("#learn-run").click();
  await expect(page.locator("#error")).toContainText("particles:");
  await expect(page.locator("#error")).not.toContainText("invalid type");
  await expect(page.locator("#particles")).toBeFocused();
  await expect(page.locator("#learn-status")).toHaveText("");
});

test("clicking a module keeps the camera following; dragging stops it", async ({ page }) => {
  await live(page, "./?robot=cross");
  // Paused, so the module stays where its screen point was read (a loaded machine draws slowly).
  await page.locator("#pause").click();
  const p = (await page.evaluate(() => (window as unknown as { cosmo: { screenPoint(m: number): [number, number] } }).cosmo.screenPoint(2)))!;
  await page.mouse.click(p[0], p[1]);
  await expect(page).toHaveURL(/fail=2%3Afix|fail=2:fix/);
  await expect(page.locator("#follow")).toBeChecked();
  await page.mouse.move(p[0], p[1] + 60);
  await page.mouse.down();
  await page.mouse.move(p[0] + 80, p[1] + 60, { steps: 5 });
  await page.mouse.up();
  await expect(page.locator("#follow")).not.toBeChecked();
});

test("copy link says copied, then what it does again", async ({ page, context }) => {
  await context.grantPermissions(["clipboard-read", "clipboard-write"]);
  await live(page, "./?robot=dog");
  await page.locator("#copy-link").click();
  await expect(page.locator("#copy-link")).toHaveText("copied");
  await expect(page.locator("#copy-link")).toHaveText("copy link");
  expect(await page.evaluate(() => navigator.clipboard.readText())).toContain("robot=dog");
});

test("on a phone the view keeps half the screen and the page scrolls on to the panels below it", async ({ page }) => {
  await page.setViewportSize({ width: 390, height: 844 });
  await live(page, "./?robot=cross");
  const view = (await page.locator("#view").boundingBox())!;
  const panel = (await page.locator("#panel").boundingBox())!;
  expect(view.height).toBeGreaterThanOrEqual(844 / 2);
  expect(view.width).toBeGreaterThanOrEqual(380);
  expect(panel.y).toBeGreaterThanOrEqual(view.y + view.height - 1);
  // The page itself scrolls, the panels at their full height below the view (not a scroll box of
  // what the view leaves): the last section is reached by scrolling the page.
  const scroll = await page.evaluate(() => ({ page: document.scrollingElement!.scrollHeight, panel: [document.getElementById("panel")!.scrollHeight, document.getElementById("panel")!.clientHeight] }));
  expect(scroll.page).toBeGreaterThan(844 * 2);
  expect(scroll.panel[0]).toBe(scroll.panel[1]);
  await page.locator("#editor").scrollIntoViewIfNeeded();
  await expect(page.locator("#editor")).toBeInViewport();
  expect(await page.evaluate(() => window.scrollY)).toBeGreaterThan(844);
});

test("the file pickers can be reached from the keyboard", async ({ page }) => {
  await live(page, "./?robot=cross");
  for (const id of ["upload", "gait-upload"]) {
    await page.locator(`#${id}`).focus();
    await expect(page.locator(`#${id}`)).toBeFocused();
  }
  // Tab moves from the gait download to the gait upload, as the controls read.
  await page.locator("#gait-download").focus();
  await page.keyboard.press("Tab");
  await expect(page.locator("#gait-upload")).toBeFocused();
});

test("clicking a module breaks it in the running simulation, which goes on instead of restarting", async ({ page }) => {
  await live(page, "./?robot=cross");
  const state = () => page.evaluate(() => {
    const c = (window as unknown as { cosmo: { frame(): { time: number } | null; robot(): { hingeStates: string[] } | null } }).cosmo;
    return { time: c.frame()?.time ?? 0, hinge: c.robot()?.hingeStates[2] };
  });
  // Well into the run, so a restart (time back to about 0) cannot pass for going on.
  await expect.poll(async () => (await state()).time, { timeout: 30_000 }).toBeGreaterThan(1.5);
  const before = (await state()).time;
  await watchTime(page);
  const p = (await page.evaluate(() => (window as unknown as { cosmo: { screenPoint(m: number): [number, number] } }).cosmo.screenPoint(2)))!;
  await page.mouse.click(p[0], p[1]);
  await expect.poll(async () => (await state()).hinge).toBe("fixed");
  expect((await state()).time).toBeGreaterThanOrEqual(before);
  // Heal mends it in place too.
  await page.locator("#heal").click();
  await expect.poll(async () => (await state()).hinge).toBe("healthy");
  expect((await state()).time).toBeGreaterThanOrEqual(before);
  // Time never went back around either action, not for a frame: no restart.
  expect(await timeWentBack(page)).toBeNull();
});

test("each demo has a legend that says what its colours are", async ({ page }) => {
  await page.goto("./demos.html?demo=rrt2d");
  const legend = page.locator("#legend .legend:visible");
  await expect(legend).toHaveCount(1);
  await expect(legend).toContainText("tree edges");
  await expect(legend).toContainText("goal region");
  // Its swatches are drawn in the tree's colour (the page's security policy drops inline styles).
  await expect(legend.locator(".swatch.tree")).toHaveCSS("background-color", "rgb(61, 123, 217)");
  await page.getByRole("tab", { name: "Differential drive" }).click();
  await expect(legend).toContainText("the robot");
  await expect(legend).toContainText("obstacle being drawn");
  await page.getByRole("tab", { name: "PSO on Ackley" }).click();
  await expect(legend).toContainText("particles");
  await expect(legend).toContainText("best point");
});

test("a budget too small for a threshold is refused, not a broken robot called healthy enough", async ({ page }) => {
  // (Found with the cross.) A threshold 2 points under the healthy robot's lowest coverage, when
  // that is 4 % or less, used to count a broken robot as "healthy enough". Two iterations of at
  // most 2 expansions of 2 s primitives: the refusal, said as `cosmo recover` says it.
  await live(page, "./?robot=snake&fail=2:fix");
  const set = { "#rec-iterations": 2, "#rec-expansions": 2, "#rec-seconds": 2, "#rec-learn": 1, "#rec-particles": 2, "#rec-rounds": 1, "#rec-threshold": "", "#rec-seed": 0 };
  for (const [id, v] of Object.entries(set)) await page.fill(id, String(v));
  const cli = spawnSync(COSMO, ["recover", "snake", "--fail", "2:fix", "--iterations", "2", "--max-expansions", "2", "--seconds", "2", "--learn-iterations", "1", "--particles", "2", "--rounds", "1", "--seed", "0"], { encoding: "utf8" });
  expect(cli.status).not.toBe(0);
  const refusal = cli.stderr.trim().split("\n").pop()!;
  expect(refusal).toMatch(/^no recovery threshold: the healthy robot's lowest coverage, \d+\.\d\d %, is not above twice the margin of 2 points/);
  await page.locator("#rec-run").click();
  await expect(page.locator("#error")).toContainText(refusal, { timeout: 60_000 });
  await expect(page.locator("#rec-outcome")).not.toContainText("healthy enough");
  await expect(page.locator("#rec-run")).toBeEnabled();
});

for (const width of [1400, 390]) {
  test(`at ${width} px legends keep each swatch with its word, file buttons and the threshold's placeholder in one piece`, async ({ page }) => {
    await page.setViewportSize({ width, height: 900 });
    await live(page, "./?robot=cross");
    // A key (swatch and word) is one line: as high as one line of its text.
    for (const key of await page.locator("#panel .legend .key").all()) {
      const h = (await key.boundingBox())!.height;
      expect(h).toBeLessThan(24);
    }
    for (const f of await page.locator("#panel .file").all()) expect((await f.boundingBox())!.height).toBeLessThan(30);
    // The threshold's placeholder fits its field.
    const fits = await page.locator("#rec-threshold").evaluate((el) => {
      const input = el as HTMLInputElement;
      const style = getComputedStyle(input);
      const g = document.createElement("canvas").getContext("2d")!;
      g.font = `${style.fontSize} ${style.fontFamily}`;
      const room = input.clientWidth - parseFloat(style.paddingLeft) - parseFloat(style.paddingRight) - 16; // the spin buttons
      return g.measureText(input.placeholder).width <= room;
    });
    expect(fits).toBe(true);
  });
}
