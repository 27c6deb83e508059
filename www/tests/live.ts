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

/**
 * Watch the simulated time on every animation frame from now on; `timeWentBack` then says
 * whether it ever went back (a restart of the run), however briefly, so a restart cannot pass
 * for going on because time had grown again by the time a test looked.
 */
export async function watchTime(page: Page) {
  await page.evaluate(() => {
    const w = window as unknown as { cosmo: Cosmo; timeWentBack: [number, number] | null };
    w.timeWentBack = null;
    let last = w.cosmo.frame()?.time ?? 0;
    const tick = () => {
      const t = w.cosmo.frame()?.time ?? 0;
      if (t < last && !w.timeWentBack) w.timeWentBack = [last, t];
      last = t;
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  });
}

/** Whether the simulated time went back since `watchTime`: [from, to], or null. */
export const timeWentBack = (page: Page) =>
  page.evaluate(() => (window as unknown as { timeWentBack: [number, number] | null }).timeWentBack);
