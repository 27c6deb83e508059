// Downloads in browser tests: click, save, return the bytes; and what an SVG or PNG looks like.
import { expect, type Page } from "@playwright/test";
import { readFileSync } from "node:fs";

/** Click `selector`, save what it downloads at `path` and return its bytes; `named`: the file
 * name the page gives it (downloads are named alike: `dog-plan.json`, `dog-learned-gaits.json`). */
export async function download(page: Page, selector: string, path: string, named?: string): Promise<Buffer> {
  const [dl] = await Promise.all([page.waitForEvent("download"), page.click(selector)]);
  if (named !== undefined) expect(dl.suggestedFilename()).toBe(named);
  await dl.saveAs(path);
  return readFileSync(path);
}

/** Drop a file named `name` holding `text` on `selector`, as a drag from the desktop does: first
 * `dragover`, then `drop`, with a real DataTransfer. `between` runs after the dragover. */
export async function dropFile(page: Page, selector: string, name: string, text: string, type: string, between?: () => Promise<void>) {
  const dt = await page.evaluateHandle(([t, n, ty]) => {
    const d = new DataTransfer();
    d.items.add(new File([t], n, { type: ty }));
    return d;
  }, [text, name, type] as const);
  await page.dispatchEvent(selector, "dragover", { dataTransfer: dt });
  await between?.();
  await page.dispatchEvent(selector, "drop", { dataTransfer: dt });
}

/** An SVG document with at least `shapes` drawn elements of `tag`, in each of `colours`. */
export function expectSvg(b: Buffer, tag: string, shapes: number, colours: string[] = []) {
  const s = b.toString("utf8");
  for (const c of colours) expect(s).toContain(`stroke="${c}"`);
  expect(s.startsWith("<svg")).toBe(true);
  expect(s.trimEnd().endsWith("</svg>")).toBe(true);
  expect(s.split(`<${tag}`).length - 1).toBeGreaterThanOrEqual(shapes);
}

/** A PNG image of at least `w` × `h` pixels. */
export function expectPng(b: Buffer, w: number, h: number) {
  expect([...b.subarray(0, 8)]).toEqual([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
  expect(b.readUInt32BE(16)).toBeGreaterThanOrEqual(w);
  expect(b.readUInt32BE(20)).toBeGreaterThanOrEqual(h);
}
