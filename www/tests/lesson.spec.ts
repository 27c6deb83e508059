// A lesson for course pages: each step is a link (robot, failures, primitive, the lesson and
// step), with a caption, the fields it fills and the panel it is about; embedded, its caption
// sits in the embed's overlay and its links stay embeds.
import { expect, test, type Page } from "@playwright/test";
import { LESSONS } from "../src/lessons";

const labels = (page: Page) => page.evaluate(() => (window as unknown as { cosmo: { labels(): string[] } }).cosmo.labels());
const robot = (page: Page) =>
  page.evaluate(() => (window as unknown as { cosmo?: { robot(): { hingeStates: string[] } | null } }).cosmo?.robot() ?? null);

test("a lesson's steps lead from the walking cross to its recovery, each a link with a caption", async ({ page }) => {
  test.setTimeout(180_000); // six page loads, each building its robot
  await page.goto("./?robot=cross");
  // The introduction offers the lesson.
  await page.locator("#intro-box").getByRole("link", { name: "the cross, from healthy to recovered" }).click();
  const box = page.getByRole("region", { name: "lesson step" });
  await expect(box).toContainText("step 1 of 9: Watch the cross walk");
  await expect(box).toContainText("Nine CoSMO modules");
  // A lesson's captions guide: the introduction stays closed.
  await expect(page.locator("#intro-box")).not.toHaveAttribute("open", "");
  await box.getByRole("link", { name: "next step: Other primitives" }).click();
  await expect(page).toHaveURL(/lesson=cross&step=2/);
  await expect(page).toHaveURL(/primitive=left/);
  await expect(page.locator('#bar [data-primitive="left"]')).toHaveClass(/active/);
  await box.getByRole("link", { name: "next step: Break its centre" }).click();
  await expect(page).toHaveURL(/fail=0(%3A|:)fix/);
  await expect.poll(async () => (await robot(page))?.hingeStates[0]).toBe("fixed");
  await expect(page.locator("#failures-panel")).toHaveClass(/lesson-focus/);
  // The planning steps fill the plan panel with a budget that shows its point quickly.
  await page.goto("./?lesson=cross&step=5&robot=cross");
  await expect(box).toContainText("How far can it get? Plan");
  await expect(page.locator("#plan-iterations")).toHaveValue("40");
  await expect(page.locator("#plan")).toBeInViewport();
  await expect(box.getByRole("link", { name: "next step: Plan the broken cross" })).toHaveAttribute("href", /fail=0%3Afix.*lesson=cross&step=6/);
  await page.goto("./?lesson=cross&step=7&robot=cross&fail=0:fix");
  await expect(page.locator("#rec-learn")).toHaveValue("2");
  await expect(page.locator("#recover")).toHaveClass(/lesson-focus/);
  await expect(box.getByRole("link", { name: "next step: Break it on the way" })).toHaveAttribute("href", /lesson=cross&step=8/);
  // Leaving keeps what is shown, without the lesson.
  await box.getByRole("link", { name: "leave the lesson" }).click();
  await expect(page).not.toHaveURL(/lesson=/);
  await expect(page).toHaveURL(/fail=0(%3A|:)fix/);
  await expect(box).toBeHidden();
});

test("a typed step link alone gives the step's robot, failures and primitive, embedded or not", async ({ page }) => {
  test.setTimeout(120_000); // five page loads, each building its robot
  const states = async () => (await robot(page))?.hingeStates;
  const healthy = Array(9).fill("healthy");
  // Step 2 turns left; step 3 has the centre stuck, step 4 a limp tip, as their captions say.
  await page.goto("./?lesson=cross&step=2");
  await expect(page.locator('#bar [data-primitive="left"]')).toHaveClass(/active/);
  await expect.poll(states).toEqual(healthy);
  await page.goto("./?lesson=cross&step=3");
  await expect.poll(states).toEqual(["fixed", ...healthy.slice(1)]);
  await expect(page.locator('#bar [data-primitive="forward"]')).toHaveClass(/active/);
  // What the page then shares says so in full.
  await expect(page).toHaveURL(/fail=0(%3A|:)fix/);
  await page.goto("./?lesson=cross&step=4");
  await expect.poll(states).toEqual(["healthy", "healthy", "free", ...healthy.slice(3)]);
  // A step the student mended stays mended in its link (`fail=` says none).
  await page.goto("./?lesson=cross&step=3&fail=");
  await expect.poll(states).toEqual(healthy);
  await expect(page).toHaveURL(/fail=&|fail=$/);
  // Embedded, "open in CoSMO Lab" opens the step as it is.
  await page.goto("./?lesson=cross&step=6&embed=1");
  await expect.poll(states).toEqual(["fixed", ...healthy.slice(1)]);
  const open = await page.locator("#embed-open").getAttribute("href");
  expect(open).toMatch(/fail=0%3Afix/);
  expect(open).toMatch(/lesson=cross&step=6/);
  expect(open).not.toMatch(/embed=1/);
});

test("each caption is true of what is on screen: the lesson numbers every module, an embed's captions speak of its own view", async ({ page }) => {
  // Step 1 speaks of "the numbers over the modules": they are there, one per module.
  await page.goto("./?lesson=cross&step=1");
  await expect.poll(async () => (await labels(page)).length).toBe(9);
  expect(await labels(page)).toContain("0 c");
  await expect(page.locator(".labels .label").filter({ hasText: /^4 / })).toBeVisible();
  // An embed shows the view and its overlay only: no caption it shows speaks of a panel, the
  // module list or a button the embed does not have.
  for (const [i, step] of LESSONS.cross.steps.entries()) {
    const shown = step.embedCaption ?? step.caption;
    expect(shown, `step ${i + 1}`).not.toMatch(/module list|panel|press|at the top/i);
  }
  await page.setViewportSize({ width: 800, height: 500 });
  await page.goto("./?lesson=cross&step=3&embed=1");
  await expect(page.locator("#embed-lesson .lesson-caption")).toHaveText(LESSONS.cross.steps[2].embedCaption!);
  // "Its label says so": the stuck centre's label says fix-joint, in the embed too.
  await expect.poll(() => labels(page)).toContain("0 c · fix-joint");
  await expect(page.locator("#embed-lesson .lesson-caption")).not.toContainText("module list");
});

test("outside a lesson a module's number shows while the mouse is over it", async ({ page }) => {
  await page.goto("./?robot=cross");
  await expect.poll(() => robot(page)).not.toBeNull();
  await page.locator("#pause").click();
  expect(await labels(page)).toEqual([]);
  // The walk paused wherever it had got to, and a gait can fold one module over another: the
  // tip of the back arm (module 4) if it shows, else the first module that does.
  const shown = await page.evaluate(() => {
    const c = (window as unknown as { cosmo: { screenPoint(m: number): [number, number] | null; moduleAt(x: number, y: number): number | null } }).cosmo;
    for (const m of [4, 0, 1, 2, 3, 5, 6, 7, 8]) {
      const at = c.screenPoint(m);
      if (at && c.moduleAt(at[0], at[1]) === m) return { m, at };
    }
    return null;
  });
  expect(shown).not.toBeNull();
  const { m, at } = shown!;
  await page.mouse.move(at[0], at[1]);
  await expect.poll(() => labels(page)).toEqual([`${m} ${["c", "f1", "f2", "b1", "b2", "l1", "l2", "r1", "r2"][m]}`]);
  // Off the robot, no label.
  const view = (await page.locator("#view canvas").first().boundingBox())!;
  await page.mouse.move(view.x + 5, view.y + view.height - 5);
  await expect.poll(() => labels(page)).toEqual([]);
});

test("a step that points at a panel keeps its own title and instruction in view, beside the view and on a phone", async ({ page }) => {
  test.setTimeout(120_000); // five page loads
  const box = page.getByRole("region", { name: "lesson step" });
  const stepInView = async (n: number) => {
    await expect(box).toContainText(`step ${n} of 9`);
    await expect(box.locator("h2")).toBeInViewport({ ratio: 1 });
    await expect(box.locator(".lesson-caption")).toBeInViewport({ ratio: 1 });
  };
  await page.setViewportSize({ width: 1400, height: 900 });
  for (const [n, panel] of [[5, "#plan"], [6, "#plan"], [7, "#recover"]] as const) {
    await page.goto(`./?lesson=cross&step=${n}`);
    await expect(page.locator(panel)).toHaveClass(/lesson-focus/);
    // The panel came into view (its heading, below the step), and the step stayed.
    await expect(page.locator(`${panel} h2`)).toBeInViewport({ ratio: 1 });
    await stepInView(n);
    const step = (await box.boundingBox())!;
    const heading = (await page.locator(`${panel} h2`).boundingBox())!;
    expect(heading.y).toBeGreaterThanOrEqual(step.y + step.height);
  }
  await page.setViewportSize({ width: 390, height: 844 });
  for (const n of [3, 6]) {
    await page.goto(`./?lesson=cross&step=${n}`);
    await stepInView(n);
    // On a phone the step leads on to its panel with a link.
    await box.getByRole("link", { name: /^go to the panel/ }).click();
    await expect(page.locator(n === 3 ? "#failures-panel h2" : "#plan h2")).toBeInViewport();
  }
});

test("an embedded step shows its caption in the overlay and its links stay embeds; the last leads to the results", async ({ page }) => {
  await page.setViewportSize({ width: 800, height: 500 });
  await page.goto("./?lesson=cross&step=9&robot=cross&fail=0:fix&embed=1");
  await expect(page.locator("#embed-lesson").getByRole("link", { name: "next: the results page" })).toHaveAttribute("href", "./results.html");
  await page.goto("./?lesson=cross&step=3&robot=cross&fail=0:fix&embed=1");
  const box = page.locator("#embed-lesson");
  await expect(box).toBeVisible();
  await expect(box).toContainText("step 3 of 9: Break its centre");
  await expect(box.getByRole("link", { name: "next step: A limp arm" })).toHaveAttribute("href", /embed=1/);
  await expect(box.getByRole("link", { name: "previous step: Other primitives" })).toHaveAttribute("href", /step=2.*embed=1|embed=1.*step=2/);
  // The view keeps most of the frame.
  const view = (await page.locator("#view").boundingBox())!;
  expect(view.height).toBeGreaterThan(0.9 * 500);
});

test("small wording: the step's links stand apart, and a touch phone is not told to use arrow keys", async ({ page, browser }) => {
  await page.goto("./?lesson=cross&step=2");
  const box = page.getByRole("region", { name: "lesson step" });
  const next = (await box.getByRole("link", { name: /^next step/ }).boundingBox())!;
  const leave = (await box.getByRole("link", { name: "leave the lesson" }).boundingBox())!;
  // "leave the lesson" does not run into the next link: on another line, or well apart.
  expect(leave.y >= next.y + next.height || leave.x >= next.x + next.width + 12).toBe(true);
  // The introduction offers the arrow keys where there are keys, not on a touch phone.
  await page.goto("./?robot=cross");
  await expect(page.locator("#intro-box .keys-hint")).toHaveText(", or with the arrow keys");
  const phone = await browser.newContext({ viewport: { width: 390, height: 844 }, hasTouch: true, isMobile: true });
  const p = await phone.newPage();
  await p.goto("./?robot=cross");
  await p.locator("#intro-box").evaluate((d) => ((d as HTMLDetailsElement).open = true));
  await expect(p.getByText("is how every hinge swings over time")).toBeVisible();
  await expect(p.locator("#intro-box .keys-hint")).toBeHidden();
  await phone.close();
});

test("a lesson remembers what the student ran: step 6 sets its coverage beside step 5's, step 7 does not plan the healthy cross again", async ({ page }, info) => {
  test.setTimeout(240_000);
  const hook = <T>(f: string) => page.evaluate((f) => (window as unknown as Record<string, Record<string, () => unknown>>).cosmo[f](), f) as Promise<T>;
  const plan = async () => {
    await expect.poll(() => robot(page)).not.toBeNull();
    for (const [id, v] of Object.entries({ "#plan-iterations": 2, "#plan-expansions": 2, "#plan-seconds": 1, "#plan-seed": 0 })) await page.fill(id, String(v));
    await page.locator("#plan-run").click();
    await expect(page.locator("#plan-status")).toContainText("done: 2/2", { timeout: 90_000 });
    return hook<{ coverage: number }>("plan");
  };
  // Step 5: the healthy cross's plan (at a test's budget).
  await page.goto("./?lesson=cross&step=5");
  const healthy = (await plan()).coverage;
  // Step 6, in the same tab: the broken cross's plan says the healthy one's coverage beside its own.
  await page.locator('a[aria-label^="next step"]').click();
  await expect(page).toHaveURL(/step=6/);
  await plan();
  await expect(page.locator("#plan-status")).toContainText(`the healthy robot: ${healthy.toFixed(2)} % at this budget`);
  // Step 7: the recovery's first healthy baseline is step 5's plan and its broken plan step 6's,
  // not run again; the report is cosmo recover's all the same.
  await page.locator('a[aria-label^="next step"]').click();
  await expect(page).toHaveURL(/step=7/);
  await expect.poll(() => robot(page)).not.toBeNull();
  for (const [id, v] of Object.entries({ "#rec-iterations": 2, "#rec-expansions": 2, "#rec-seconds": 1, "#rec-learn": 1, "#rec-particles": 2, "#rec-rounds": 0, "#rec-seed": 0, "#rec-margin": 0.1 })) await page.fill(id, String(v));
  await page.locator("#rec-run").click();
  await expect(page.locator("#rec-outcome")).toContainText("Outcome:", { timeout: 180_000 });
  const r = await hook<{ reused: number; report: string }>("recovery");
  // Two plans not run again: its first healthy baseline (step 5's plan) and its plan of the
  // broken cross (step 6's).
  expect(r.reused).toBe(2);
  const browser = JSON.parse(r.report);
  expect(browser.healthy_coverage_percent[0]).toBe(healthy);
  const { execFileSync } = await import("node:child_process");
  const { resolve } = await import("node:path");
  const cosmoBin = process.env.COSMO_BIN ?? resolve(__dirname, "../../target/debug/cosmo");
  const cli = JSON.parse(execFileSync(cosmoBin, ["recover", "cross", "--fail", "0:fix", "--iterations", "2", "--max-expansions", "2", "--seconds", "1", "--learn-iterations", "1", "--particles", "2", "--rounds", "0", "--seed", "0", "--margin", "0.1", "--json"], { encoding: "utf8" }));
  for (const k of ["healthy_coverage_percent", "threshold_percent", "steps", "outcome"]) expect(browser[k], k).toEqual(cli[k]);
  void info;
});
