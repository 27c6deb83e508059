// What a run costs, said before it starts: its work (the module-seconds it simulates, at most)
// over a rate (module-seconds simulated per second of wall time). The rate is the one the last
// finished run measured in this browser (kept in localStorage); before any run, the one
// measured on our 2-core test machine. Learn, plan and recover say their estimate beside their
// button, and a long one says so.

/** Module-seconds one pool worker simulates per second, measured on our 2-core test machine:
 * the cross's 15 s evaluation (9 modules) took 521 ms in Chromium, release build (README,
 * "Speed"). A test build (dev profile) is slower. */
export const TEST_MACHINE_RATE_PER_WORKER = (15 * 9) / 0.521;

const KEY = "cosmo-lab-rate";

/** Runs longer than this are called long, with the advice to try a smaller budget first. */
const LONG_S = 15 * 60;

/** The rate to estimate with, for a pool of `workers`, and where it comes from. */
export function rate(workers: number): { perSecond: number; measured: boolean } {
  try {
    const kept = Number(localStorage.getItem(KEY));
    if (Number.isFinite(kept) && kept > 0) return { perSecond: kept, measured: true };
  } catch {
    // no storage (a sandboxed embed): the test machine's rate
  }
  return { perSecond: TEST_MACHINE_RATE_PER_WORKER * Math.max(1, workers), measured: false };
}

/** Keep the rate a finished run measured: `moduleSeconds` simulated in `wallSeconds`. Runs of
 * under two seconds measure start-up more than simulation and are not kept. */
export function recordRate(moduleSeconds: number, wallSeconds: number) {
  if (!(wallSeconds >= 2) || !(moduleSeconds > 0)) return;
  try {
    localStorage.setItem(KEY, String(moduleSeconds / wallSeconds));
  } catch {
    // no storage: nothing kept
  }
}

/** "3 min", "1.2 h", "40 s". */
export function duration(s: number): string {
  if (s < 90) return `${Math.max(1, Math.round(s))} s`;
  if (s < 90 * 60) return `${Math.round(s / 60)} min`;
  return `${(s / 3600).toFixed(1)} h`;
}

/** The estimate of a run of `moduleSeconds` (at most), in words. */
export function estimate(moduleSeconds: number, workers: number): { seconds: number; text: string } {
  const r = rate(workers);
  const seconds = moduleSeconds / r.perSecond;
  const source = r.measured ? "at the rate the last run measured in this browser" : "at the rate of our 2-core test machine";
  const long = seconds > LONG_S ? ": a long run; try a smaller budget first" : "";
  return { seconds, text: `at most about ${duration(seconds)} ${source}${long}` };
}
