// Downloads in browser tests: click, save, return the bytes; and what an SVG or PNG looks like.
import { expect, type Page } from "@playwright/test";
import { readFileSync } from "node:fs";

export async function download(page: Page, selector: string, path: string): Promise<Buffer> {
  const [dl] = await Promise.all([page.waitForEvent("download"), page.click(selector)]);
  await dl.saveAs(path);
  return readFileSync(path);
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
