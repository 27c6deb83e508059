// A first visit: every page links to the others, and the app opens with an introduction in
// plain words that is dismissed once and opened again by its help button.
import { expect, test } from "@playwright/test";

test("each page links to the app, the demos and the results, marking where you are", async ({ page }) => {
  for (const [url, here] of [["./", "app"], ["./demos.html", "demos"], ["./results.html", "results"], ["./method.html", "method"]]) {
    await page.goto(url);
    const nav = page.getByRole("navigation", { name: "CoSMO Lab pages" });
    await expect(nav.getByRole("link")).toHaveText(["app", "demos", "results", "method"]);
    await expect(nav.locator('[aria-current="page"]')).toHaveText(here);
    // And opens with what the page is for, in plain words.
    const opening = { app: "#intro-box", demos: "#demos-intro", results: "#findings .hint", method: "#method h1" }[here]!;
    await expect(page.locator(opening)).toBeVisible();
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

test("the equation labels on screen lead into the method, at their section", async ({ page }) => {
  await page.goto("./?robot=cross");
  const label = page.locator("#recover h2").getByRole("link", { name: "A5" });
  await expect(label).toHaveAttribute("href", "./method.html#A5");
  await label.click();
  await expect(page).toHaveURL(/method\.html#A5$/);
  // The section of the method it names, in view.
  const home = page.locator("#A5");
  await expect(home).toHaveCount(1);
  await expect(page.locator("h2", { has: home })).toContainText("§8 Recovery (A5)");
  await expect(page.locator("h2", { has: home })).toBeInViewport();
  // Every label the app shows has its home there.
  for (const id of ["A1", "A4", "E2.2", "s6.3"]) await expect(page.locator(`[id="${id}"]`)).toHaveCount(1);
  // Links to repository files the app does not ship say where they are.
  await expect(page.locator("#method")).toContainText("(docs/physics.md in the repository)");
});
