// Sharing and embedding: an edited robot is kept in the link (compressed), the share dialog
// gives the link and an iframe snippet of what is shown, and an embed has its own controls.
import { deflateRawSync } from "node:zlib";
import { expect, test, type Page } from "@playwright/test";

import { cosmo, live } from "./live";

/** Add a module in front of the cross's forward arm from the grid editor (it applies itself). */
async function editCross(page: Page) {
  await live(page, "./?robot=cross&primitive=backward");
  await page.locator('#grid .cell[data-x="3"][data-y="0"]').click();
  await expect.poll(async () => (await cosmo(page)).robot?.modules).toBe(10);
}

test("an edited robot is kept in the link, so a reload or a shared link shows it", async ({ page, context }) => {
  await context.grantPermissions(["clipboard-read", "clipboard-write"]);
  await editCross(page);
  await expect(page).toHaveURL(/[?&]text=[\w-]+/);
  // Compressed: shorter than the file it carries.
  const text = await page.locator("#editor").inputValue();
  const code = new URL(page.url()).searchParams.get("text")!;
  expect(code.length).toBeLessThan(text.length);
  await page.locator("#copy-link").click();
  const copied = await page.evaluate(() => navigator.clipboard.readText());
  expect(copied).toContain(`text=${code}`);
  // A fresh page from that link shows the edited robot, its text and primitive.
  const other = await context.newPage();
  await live(other, copied);
  expect((await cosmo(other)).robot?.modules).toBe(10);
  await expect(other.locator("#editor")).toHaveValue(text);
  await expect(other.locator('#bar [data-primitive="backward"]')).toHaveClass(/active/);
  // Back to a shipped robot: the link no longer carries a file.
  await other.locator("#robot").selectOption("dog");
  await expect(other).not.toHaveURL(/text=/);
});

test("a link whose robot file is damaged says so and shows the shipped robot", async ({ page }) => {
  await live(page, "./?robot=dog&text=bm90LWRlZmxhdGU");
  await expect(page.locator("#error")).toContainText("robot file in this link is cut short or damaged");
  expect((await cosmo(page)).robot?.name).toBe("robots/dog.robot");
  // A link carrying a file that inflates but is no robot: its own error, and the shipped robot.
  const code = deflateRawSync(Buffer.from("name x\nmodule a 0 0 sideways\n")).toString("base64url");
  await live(page, `./?robot=dog&file=x.robot&text=${code}`);
  await expect(page.locator("#error")).toContainText("the robot file in this link (x.robot) does not load");
  await expect(page.locator("#error")).toContainText("x.robot:2");
  expect((await cosmo(page)).robot?.name).toBe("robots/dog.robot");
  await expect(page).not.toHaveURL(/text=/);
});

test("the share dialog gives the link and an embed snippet of what is shown", async ({ page, context }) => {
  await editCross(page);
  await page.getByRole("button", { name: "share / embed" }).click();
  const dialog = page.getByRole("dialog", { name: "Share or embed what is shown" });
  await expect(dialog).toBeVisible();
  await expect(dialog.getByLabel("Link")).toHaveValue(page.url());
  const snippet = dialog.getByLabel("Embed snippet (HTML for a course page)");
  await expect(snippet).toHaveValue(/^<iframe src="[^"]*embed=1[^"]*" width="800" height="500" title="CoSMO Lab: the /);
  await dialog.getByLabel("Embed width").fill("640");
  await expect(snippet).toHaveValue(/width="640" height="500"/);
  // The snippet's address opens the edited robot as an embed.
  const src = (await snippet.inputValue()).match(/src="([^"]*)"/)![1].replace(/&amp;/g, "&");
  expect(src).toContain("text=");
  const embed = await context.newPage();
  await embed.setViewportSize({ width: 640, height: 500 });
  await live(embed, src);
  expect((await cosmo(embed)).robot?.modules).toBe(10);
  await expect(embed.locator("#embed-overlay")).toBeVisible();
  await dialog.getByRole("button", { name: "close" }).click();
  await expect(dialog).toBeHidden();
});

test("an embed has primitive buttons, heal, a legend and a link to the full app at the same state", async ({ page }) => {
  await page.setViewportSize({ width: 800, height: 500 });
  await live(page, "./?robot=dog&embed=1");
  const overlay = page.locator("#embed-overlay");
  await expect(overlay).toBeVisible();
  await expect(page.locator("#panel")).toBeHidden();
  // The view takes the frame.
  const box = (await page.locator("#view").boundingBox())!;
  expect(box.width * box.height).toBeGreaterThan(0.9 * 800 * 500);
  await expect(overlay.locator("#embed-legend")).toContainText("fix-joint");
  await expect(overlay.locator("#embed-legend")).toContainText("free-joint");
  await overlay.getByRole("button", { name: "→" }).click();
  await expect(page).toHaveURL(/primitive=right/);
  await expect(overlay.getByRole("button", { name: "→" })).toHaveClass(/active/);
  // Break a module by clicking it, then heal from the overlay.
  // (The module lowest on the screen: the overlay covers the top of the view.)
  const [m, p] = await page.evaluate(() => {
    const c = (window as unknown as { cosmo: { screenPoint(m: number): [number, number] } }).cosmo;
    const points = Array.from({ length: 9 }, (_, i) => [i, c.screenPoint(i)] as [number, [number, number]]);
    return points.sort((a, b) => b[1][1] - a[1][1])[0];
  });
  await page.mouse.click(p[0], p[1]);
  await expect.poll(async () => (await cosmo(page)).robot?.hingeStates[m]).toBe("fixed");
  const open = overlay.getByRole("link", { name: "open in CoSMO Lab ↗" });
  await expect(open).toHaveAttribute("href", new RegExp(`robot=dog.*fail=${m}(%3A|:)fix.*primitive=right`));
  expect(await open.getAttribute("href")).not.toContain("embed=1");
  await overlay.getByRole("button", { name: "heal" }).click();
  await expect.poll(async () => (await cosmo(page)).robot?.hingeStates[m]).toBe("healthy");
  await expect(open).not.toHaveAttribute("href", /fail=/);
  // In a phone-sized frame too the view takes the frame (no panels to leave room for).
  await page.setViewportSize({ width: 390, height: 844 });
  await expect.poll(async () => (await page.locator("#view").boundingBox())!.height).toBeGreaterThan(0.9 * 844);
});

const screenPoints = (page: Page, modules: number) =>
  page.evaluate((n) => {
    const c = (window as unknown as { cosmo: { screenPoint(m: number): [number, number] | null } }).cosmo;
    return Array.from({ length: n }, (_, m) => c.screenPoint(m)!);
  }, modules);
const extent = (ps: [number, number][]) => Math.max(Math.max(...ps.map((p) => p[0])) - Math.min(...ps.map((p) => p[0])), Math.max(...ps.map((p) => p[1])) - Math.min(...ps.map((p) => p[1])));

test("an embed frames the robot to its view, keeps labels off what they name, and has reset-view and full-screen controls", async ({ page }) => {
  // A small embed: the overlay is one row, and a broken module's label sits over it, not on it.
  await page.setViewportSize({ width: 400, height: 300 });
  await live(page, "./?robot=cross&fail=0:fix&embed=1");
  const overlay = page.locator("#embed-overlay");
  expect((await overlay.boundingBox())!.height).toBeLessThanOrEqual(0.2 * 300);
  await page.locator("#pause").evaluate((b) => (b as HTMLButtonElement).click());
  const label = (await page.locator(".labels .label", { hasText: "fix-joint" }).boundingBox())!;
  const [x, y] = (await screenPoints(page, 1))[0];
  expect(x >= label.x && x <= label.x + label.width && y >= label.y && y <= label.y + label.height, "the label covers its module").toBe(false);
  // A 960 × 540 embed: the robot fills a good part of the view, not a corner of it.
  await page.setViewportSize({ width: 960, height: 540 });
  // Measured once the view has taken its new size: the page's layout changes at once, the
  // camera's aspect and framing when the view's resize observer runs and the next frame is
  // drawn, so a measurement in between (a loaded machine's wider gap) sees the old camera
  // stretched to the new box. A value that holds over four frames (at least one drawn) is the
  // settled one.
  const settled = async () => {
    const before = extent(await screenPoints(page, 9));
    await page.evaluate(async () => {
      for (let i = 0; i < 4; i++) await new Promise((r) => requestAnimationFrame(r));
    });
    const after = extent(await screenPoints(page, 9));
    return Math.abs(after - before) < 0.5 ? after : 0;
  };
  await expect.poll(settled).toBeGreaterThan(0.4 * 540);
  const framed = await settled();
  expect(framed).toBeGreaterThan(0.4 * 540);
  // Zoomed far out by hand, "reset view" frames it again.
  await page.mouse.move(480, 300);
  for (let i = 0; i < 6; i++) await page.mouse.wheel(0, 600);
  await expect.poll(async () => extent(await screenPoints(page, 9))).toBeLessThan(0.6 * framed);
  await overlay.getByRole("button", { name: "reset view" }).click();
  await expect.poll(async () => extent(await screenPoints(page, 9))).toBeGreaterThan(0.9 * framed);
  // Full screen, and back.
  const full = overlay.getByRole("button", { name: "full screen" });
  await full.click();
  await expect.poll(() => page.evaluate(() => document.fullscreenElement !== null)).toBe(true);
  await expect(overlay.getByRole("button", { name: "exit full screen" })).toBeVisible();
  await overlay.getByRole("button", { name: "exit full screen" }).click();
  await expect.poll(() => page.evaluate(() => document.fullscreenElement === null)).toBe(true);
});
