// Keyboard and assistive technology: axe-core finds no serious or critical violation on any
// page; every control has a name no other control shares; the modules can be chosen and broken
// from the keyboard and say their state in words; the demos' tabs are tabs.
import AxeBuilder from "@axe-core/playwright";
import { expect, test, type Page } from "@playwright/test";
import { timeWentBack, watchTime } from "./live";

const PAGES = ["./?robot=cross", "./demos.html", "./results.html", "./?robot=cross&embed=1"];

/** Wait until the page has drawn what it opens with (the app: its module list). */
async function ready(page: Page, url: string) {
  await page.goto(url);
  if (!url.includes("html")) await expect(page.locator("#module-list button")).toHaveCount(9);
  await page.waitForLoadState("networkidle");
}

for (const url of PAGES) {
  test(`axe: no serious or critical violation on ${url}`, async ({ page }) => {
    await ready(page, url);
    const result = await new AxeBuilder({ page }).analyze();
    const bad = result.violations.filter((v) => v.impact === "serious" || v.impact === "critical");
    const said = bad.map((v) => `${v.id} (${v.impact}): ${v.help}\n  ${v.nodes.map((n) => n.target.join(" ")).join("\n  ")}`);
    expect(said.join("\n")).toBe("");
  });
}

/** Every control's role and accessible name, from the accessibility tree. */
async function controls(page: Page): Promise<string[]> {
  const tree = await page.locator("body").ariaSnapshot();
  const roles = "button|checkbox|spinbutton|combobox|link|slider|radio|textbox|tab|switch";
  const re = new RegExp(`^\\s*- '?(${roles}) "([^"]*)"`);
  return tree.split("\n").flatMap((line) => {
    const m = re.exec(line);
    return m ? [`${m[1]} "${m[2]}"`] : [];
  });
}

for (const url of ["./?robot=cross", "./demos.html", "./results.html"]) {
  test(`every control on ${url} has a name of its own`, async ({ page }) => {
    await ready(page, url);
    const all = await controls(page);
    expect(all.length).toBeGreaterThan(5);
    // Names only (a "forward" checkbox beside a "forward" button is as confusing as two buttons).
    const names = all.map((c) => c.slice(c.indexOf('"')).toLowerCase());
    const repeated = [...new Set(names.filter((n, i) => names.indexOf(n) !== i))];
    expect(repeated, all.join("\n")).toEqual([]);
  });
}

test("a module is chosen and broken from the keyboard, and says its state in words", async ({ page }) => {
  await ready(page, "./?robot=cross");
  const time = () => page.evaluate(() => (window as unknown as { cosmo: { frame(): { time: number } | null } }).cosmo.frame()?.time ?? 0);
  await expect.poll(time, { timeout: 30_000 }).toBeGreaterThan(1);
  const before = await time();
  await watchTime(page);
  const b = page.locator('#module-list button[data-module="4"]');
  await expect(b).toHaveAccessibleName("4 b2: healthy");
  // Tab from the list's first module to the fifth, then press it.
  await page.locator('#module-list button[data-module="0"]').focus();
  for (let i = 0; i < 4; i++) await page.keyboard.press("Tab");
  await expect(b).toBeFocused();
  // Focused, it is labelled in the view (the selected module).
  await expect.poll(() => page.evaluate(() => (window as unknown as { cosmo: { labels(): string[] } }).cosmo.labels())).toEqual(["4 b2"]);
  await page.keyboard.press("Enter");
  await expect(b).toHaveAccessibleName("4 b2: fix-joint");
  await expect(page).toHaveURL(/fail=4(%3A|:)fix/);
  const hinge = () => page.evaluate(() => (window as unknown as { cosmo: { robot(): { hingeStates: string[] } } }).cosmo.robot().hingeStates[4]);
  expect(await hinge()).toBe("fixed");
  // The broken module's label in the view says so in words, not only in red.
  await expect.poll(() => page.evaluate(() => (window as unknown as { cosmo: { labels(): string[] } }).cosmo.labels())).toEqual(["4 b2 · fix-joint"]);
  await page.keyboard.press("Space");
  await expect(b).toHaveAccessibleName("4 b2: free-joint");
  await expect(b).toHaveClass(/free/);
  await page.keyboard.press("Enter");
  await expect(b).toHaveAccessibleName("4 b2: healthy");
  await expect(page).not.toHaveURL(/fail=/);
  // None of it restarted the run: time never went back, not for a frame.
  expect(await time()).toBeGreaterThanOrEqual(before);
  expect(await timeWentBack(page)).toBeNull();
  // Every module labelled, on request.
  await page.getByRole("checkbox", { name: "label every module in the view" }).check();
  await expect.poll(async () => (await page.evaluate(() => (window as unknown as { cosmo: { labels(): string[] } }).cosmo.labels())).length).toBe(9);
});

test("the demos' tabs are tabs: one selected, arrow keys move between them", async ({ page }) => {
  await page.goto("./demos.html?demo=rrt2d");
  const tabs = page.getByRole("tablist", { name: "demo" }).getByRole("tab");
  await expect(tabs).toHaveCount(4);
  const first = page.getByRole("tab", { name: "RRT in 2D" });
  await expect(first).toHaveAttribute("aria-selected", "true");
  await first.focus();
  await page.keyboard.press("ArrowRight");
  const second = page.getByRole("tab", { name: "RRT in 3D" });
  await expect(second).toBeFocused();
  await expect(second).toHaveAttribute("aria-selected", "true");
  await expect(first).toHaveAttribute("aria-selected", "false");
  await expect(page).toHaveURL(/demo=rrt3d/);
  await page.keyboard.press("End");
  await expect(page.getByRole("tab", { name: "PSO on Ackley" })).toHaveAttribute("aria-selected", "true");
  await expect(page.getByRole("tabpanel")).toHaveAttribute("aria-labelledby", "tab-pso");
});

test("the arrow keys belong to the focused control; elsewhere they choose the primitive", async ({ page }) => {
  // The dog, between the cross and the lizard in the picker: all three have the four primitives.
  await page.goto("./?robot=dog");
  await expect(page.locator("#module-list button").first()).toBeVisible();
  const active = () => page.locator("#bar [data-primitive].active").getAttribute("data-primitive");
  await expect.poll(active).toBe("forward");
  // On the robot picker (and in a field) the arrows are the control's, not a primitive.
  await page.locator("#robot").focus();
  await page.keyboard.press("ArrowLeft");
  await page.keyboard.press("ArrowDown");
  await page.locator("#plan-iterations").focus();
  await page.keyboard.press("ArrowRight");
  expect(await active()).toBe("forward");
  await expect(page).toHaveURL(/primitive=forward/);
  // Off the controls they choose it.
  await page.locator("#plan-iterations").blur();
  await expect(page.locator('#bar [data-primitive="left"]')).toBeEnabled();
  await page.keyboard.press("ArrowLeft");
  await expect.poll(active).toBe("left");
});

test("starting and cancelling from the keyboard keeps focus on the control that now makes sense", async ({ page }) => {
  await page.goto("./?robot=cross&fail=4:free");
  await expect(page.locator("#module-list button")).toHaveCount(9);
  for (const [run, cancel, status] of [
    ["#learn-run", "#learn-cancel", "#learn-status"],
    ["#plan-run", "#plan-cancel", "#plan-status"],
    ["#rec-run", "#rec-cancel", "#rec-status"],
  ]) {
    await page.locator(run).focus();
    await page.keyboard.press("Enter");
    // Running: the start button is disabled and focus is on cancel, not dropped to the page.
    await expect(page.locator(cancel)).toBeFocused();
    await expect(page.locator(run)).toBeDisabled();
    await page.keyboard.press("Enter");
    await expect(page.locator(status)).toContainText("cancelled");
    await expect(page.locator(run)).toBeFocused();
  }
});

test("coverage links to its definition wherever it is shown, and the definition is there", async ({ page }) => {
  for (const [url, n] of [["./?robot=cross", 2], ["./results.html", 1]] as const) {
    await page.goto(url);
    await expect(page.locator('.coverage-def a[href="./method.html#s6.4"]')).toHaveCount(n);
  }
  await page.locator('.coverage-def a[href="./method.html#s6.4"]').click();
  await expect(page.locator("#s6\\.4")).toContainText("Coverage");
  await expect(page.locator("#s6\\.4")).toBeInViewport();
});

test("undo last takes back the last failure, then the one before, in the running simulation", async ({ page }) => {
  await page.goto("./?robot=cross");
  await expect(page.locator("#module-list button")).toHaveCount(9);
  const states = () => page.evaluate(() => (window as unknown as { cosmo: { robot(): { hingeStates: string[] } } }).cosmo.robot().hingeStates);
  const undo = page.getByRole("button", { name: "undo last" });
  await expect(undo).toBeDisabled();
  await watchTime(page);
  await page.locator('#module-list button[data-module="4"]').click();
  await page.locator('#module-list button[data-module="2"]').click();
  await page.locator('#module-list button[data-module="2"]').click();
  await expect.poll(async () => [(await states())[2], (await states())[4]]).toEqual(["free", "fixed"]);
  await undo.click();
  await expect.poll(async () => (await states())[2]).toBe("fixed");
  await undo.click();
  await expect.poll(async () => (await states())[2]).toBe("healthy");
  await expect(page).toHaveURL(/fail=4(%3A|:)fix/);
  await undo.click();
  await expect.poll(async () => (await states())[4]).toBe("healthy");
  await expect(page).not.toHaveURL(/fail=/);
  await expect(undo).toBeDisabled();
  expect(await timeWentBack(page)).toBeNull();
});
