// A first visit: every page links to the others, and the app opens with an introduction in
// plain words that is dismissed once and opened again by its help button.
import { expect, test } from "@playwright/test";

test("each page links to the app, the demos and the results, marking where you are", async ({ page }) => {
  for (const [url, here] of [["./", "app"], ["./demos.html", "demos"], ["./results.html", "results"]]) {
    await page.goto(url);
    const nav = page.getByRole("navigation", { name: "CoSMO Lab pages" });
    await expect(nav.getByRole("link")).toHaveText(["app", "demos", "results"]);
    await expect(nav.locator('[aria-current="page"]')).toHaveText(here);
  }
  // The links lead there, from any page.
  await page.getByRole("navigation", { name: "CoSMO Lab pages" }).getByRole("link", { name: "demos" }).click();
  // (The demos page then writes its demo and seed into the address.)
  await expect(page).toHaveURL(/demos\.html(\?|$)/);
  await page.getByRole("navigation", { name: "CoSMO Lab pages" }).getByRole("link", { name: "app" }).click();
  await expect(page.locator("#intro-box")).toBeVisible();
});

test("the introduction opens on a first visit, stays closed once dismissed, and help reopens it", async ({ page }) => {
  await page.goto("./?robot=cross");
  const box = page.locator("#intro-box");
  await expect(box).toHaveAttribute("open", "");
  for (const word of ["CoSMO module", "primitive", "fix-joint", "free-joint", "Coverage", "Recovery"]) await expect(box).toContainText(word);
  // Each idea links to the control that shows it.
  for (const id of ["learn", "failures-panel", "plan", "recover"]) await expect(box.locator(`a[href="#${id}"]`)).toHaveCount(1);
  await page.locator("#intro-done").click();
  await expect(box).not.toHaveAttribute("open", "");
  await page.reload();
  await expect(page.locator("#intro-box")).not.toHaveAttribute("open", "");
  await page.locator("#help").click();
  await expect(page.locator("#intro-box")).toHaveAttribute("open", "");
  await expect(page.locator("#intro-box")).toBeInViewport();
});

test("an embed does not open the introduction", async ({ page }) => {
  await page.goto("./?robot=dog&embed=1");
  await expect(page.locator("#intro-box")).not.toHaveAttribute("open", "");
});
