// Every page keeps its Content-Security-Policy: the policy allows WebAssembly but never
// 'unsafe-eval' or inline scripts, and nothing the page does while it opens and runs is
// blocked by it (a securitypolicyviolation event would say so; an inline script shows the
// listener hears one).
import { expect, test, type Page } from "@playwright/test";
import { live } from "./live";

async function violations(page: Page): Promise<string[]> {
  return page.evaluate(() => (window as unknown as { cspViolations: string[] }).cspViolations);
}

for (const [url, name] of [
  ["./?robot=cross", "the app"],
  ["./?embed=1&robot=dog", "an embed"],
  ["./demos.html", "the demos"],
  ["./results.html", "the results"],
  ["./method.html", "the method"],
]) {
  test(`${name} runs within its Content-Security-Policy`, async ({ page }) => {
    await page.addInitScript(() => {
      const seen: string[] = [];
      (window as unknown as { cspViolations: string[] }).cspViolations = seen;
      document.addEventListener("securitypolicyviolation", (e) => seen.push(`${e.effectiveDirective} ${e.blockedURI}`));
    });
    if (url.startsWith("./?")) await live(page, url);
    else {
      await page.goto(url);
      await page.waitForLoadState("networkidle");
    }
    const policy = await page.locator('meta[http-equiv="Content-Security-Policy"]').getAttribute("content");
    expect(policy).toMatch(/script-src 'self'( 'wasm-unsafe-eval')?;/);
    expect(policy).not.toMatch(/'unsafe-eval'|'unsafe-inline'/);
    expect(await violations(page)).toEqual([]);
    // The listener hears a violation: an inline script, which the policy forbids.
    await page.evaluate(() => {
      const script = document.createElement("script");
      script.textContent = "window.inlineRan = true";
      document.head.append(script);
    });
    await expect.poll(() => violations(page)).toEqual([expect.stringMatching(/^script-src/)]);
    expect(await page.evaluate(() => (window as unknown as { inlineRan?: boolean }).inlineRan)).toBeUndefined();
  });
}
