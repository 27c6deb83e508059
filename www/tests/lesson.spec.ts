// A lesson for course pages: each step is a link (robot, failures, primitive, the lesson and
// step), with a caption, the fields it fills and the panel it is about; embedded, its caption
// sits in the embed's overlay and its links stay embeds.
import { expect, test, type Page } from "@playwright/test";

const robot = (page: Page) =>
  page.evaluate(() => (window as unknown as { cosmo: { robot(): { hingeStates: string[] } | null } }).cosmo.robot());

test("a lesson's steps lead from the walking cross to its recovery, each a link with a caption", async ({ page }) => {
  test.setTimeout(180_000); // six page loads, each building its robot
  await page.goto("./?robot=cross");
  // The introduction offers the lesson.
  await page.locator("#intro-box").getByRole("link", { name: "the cross, from healthy to recovered" }).click();
  const box = page.getByRole("region", { name: "lesson step" });
  await expect(box).toContainText("step 1 of 8: Watch the cross walk");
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
  await expect(box.getByRole("link", { name: "next step: What the experiments found" })).toHaveAttribute("href", /lesson=cross&step=8/);
  // Leaving keeps what is shown, without the lesson.
  await box.getByRole("link", { name: "leave the lesson" }).click();
  await expect(page).not.toHaveURL(/lesson=/);
  await expect(page).toHaveURL(/fail=0(%3A|:)fix/);
  await expect(box).toBeHidden();
});

test("an embedded step shows its caption in the overlay and its links stay embeds; the last leads to the results", async ({ page }) => {
  await page.setViewportSize({ width: 800, height: 500 });
  await page.goto("./?lesson=cross&step=8&robot=cross&fail=0:fix&embed=1");
  await expect(page.locator("#embed-lesson").getByRole("link", { name: "next: the results page" })).toHaveAttribute("href", "./results.html");
  await page.goto("./?lesson=cross&step=3&robot=cross&fail=0:fix&embed=1");
  const box = page.locator("#embed-lesson");
  await expect(box).toBeVisible();
  await expect(box).toContainText("step 3 of 8: Break its centre");
  await expect(box.getByRole("link", { name: "next step: A limp arm" })).toHaveAttribute("href", /embed=1/);
  await expect(box.getByRole("link", { name: "previous step: Other primitives" })).toHaveAttribute("href", /step=2.*embed=1|embed=1.*step=2/);
  // The view keeps most of the frame.
  const view = (await page.locator("#view").boundingBox())!;
  expect(view.height).toBeGreaterThan(0.9 * 500);
});
