// What the app shows, read through its test hooks (window.cosmo), and a page opened until its
// robot is simulating: shared by the browser tests.
import { expect, type Page } from "@playwright/test";

interface Cosmo { frame(): { time: number } | null; robot(): { name: string; modules: number; hingeStates: string[] } | null }

/** The latest frame and the robot shown. */
export const cosmo = (page: Page) => page.evaluate(() => {
  const c = (window as unknown as { cosmo: Cosmo }).cosmo;
  return { frame: c.frame(), robot: c.robot() };
});

/** Open `url` and wait until its robot has simulated a little. */
export async function live(page: Page, url: string) {
  await page.goto(url);
  await expect.poll(async () => (await cosmo(page)).frame?.time ?? 0, { timeout: 30_000 }).toBeGreaterThan(0.2);
}
