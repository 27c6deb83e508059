// The grid editor: the robot file's modules on the ground layer (z = 0) as a grid of cells.
// Clicking an empty cell adds a module, clicking a module removes it, and in "rotate" mode (or
// with shift) a click turns its hinge to the next orientation. Every edit is an edit of the
// text, line by line, so comments and the rest of the file stay; the core's parser stays the
// judge of validity. This scanner only finds the module lines to draw and edit.

export const ORIENTATIONS = ["pitch-y", "pitch-x", "rolled", "rolled-y"] as const;
/** What each orientation's hinge looks like from above. */
const GLYPH: Record<string, string> = { "pitch-y": "↕", "pitch-x": "↔", rolled: "⟳", "rolled-y": "⟲" };

export interface ModuleLine {
  /** 0-based line index in the text. */
  line: number;
  id: string;
  x: number;
  y: number;
  z: number;
  orientation: string;
}

/** The `module` statements of a robot file, as far as they read. */
export function scanModules(text: string): ModuleLine[] {
  const out: ModuleLine[] = [];
  text.split("\n").forEach((raw, line) => {
    const w = raw.split("#")[0].trim().split(/\s+/);
    if (w[0] !== "module" || (w.length !== 5 && w.length !== 6)) return;
    const nums = w.slice(2, w.length - 1).map(Number);
    if (nums.some((n) => !Number.isInteger(n))) return;
    out.push({ line, id: w[1], x: nums[0], y: nums[1], z: nums[2] ?? 0, orientation: w[w.length - 1] });
  });
  return out;
}

/** The text with a module added in cell (x, y), lying flat, hinge pitch-y, after the last module. */
export function addModule(text: string, x: number, y: number): string {
  const mods = scanModules(text);
  const ids = new Set(mods.map((m) => m.id));
  let n = mods.length;
  while (ids.has(`m${n}`)) n++;
  const lines = text.split("\n");
  const at = mods.length ? mods[mods.length - 1].line + 1 : lines.length;
  lines.splice(at, 0, `module m${n} ${x} ${y} pitch-y`);
  return lines.join("\n");
}

/** The text without module `id`: its line and the dock lines naming it. */
export function removeModule(text: string, id: string): string {
  return text
    .split("\n")
    .filter((raw) => {
      const w = raw.split("#")[0].trim().split(/\s+/);
      if (w[0] === "module" && w[1] === id) return false;
      if (w[0] === "dock" && (w[1] === id || w[2] === id)) return false;
      return true;
    })
    .join("\n");
}

/** The text with module `id`'s hinge turned to the next orientation. */
export function rotateModule(text: string, id: string): string {
  const m = scanModules(text).find((x) => x.id === id);
  if (!m) return text;
  const i = ORIENTATIONS.indexOf(m.orientation as (typeof ORIENTATIONS)[number]);
  const next = ORIENTATIONS[(i + 1) % ORIENTATIONS.length];
  const lines = text.split("\n");
  const [code, ...comment] = lines[m.line].split("#");
  const words = code.trim().split(/\s+/);
  words[words.length - 1] = next;
  lines[m.line] = words.join(" ") + (comment.length ? `  #${comment.join("#")}` : "");
  return lines.join("\n");
}

/** Draw the grid into `host`; `onEdit` gets the edited text. */
export function drawGrid(host: HTMLElement, text: string, rotate: () => boolean, onEdit: (text: string) => void) {
  const mods = scanModules(text).filter((m) => m.z === 0);
  const xs = mods.map((m) => m.x);
  const ys = mods.map((m) => m.y);
  const pad = 2;
  const x0 = Math.min(0, ...xs) - pad;
  const x1 = Math.max(0, ...xs) + pad;
  const y0 = Math.min(0, ...ys) - pad;
  const y1 = Math.max(0, ...ys) + pad;
  const cells: HTMLElement[] = [];
  // Rows from +y (left of the robot, top of the grid) down; columns along +x (forward, right).
  for (let y = y1; y >= y0; y--) {
    for (let x = x0; x <= x1; x++) {
      const b = document.createElement("button");
      b.className = "cell";
      b.dataset.x = String(x);
      b.dataset.y = String(y);
      const m = mods.find((q) => q.x === x && q.y === y);
      if (m) {
        b.classList.add("module");
        b.textContent = GLYPH[m.orientation] ?? "?";
        b.title = `${m.id} (${x}, ${y}) ${m.orientation}: click to remove, shift-click to rotate`;
        b.dataset.id = m.id;
      } else {
        b.title = `(${x}, ${y}): click to add a module`;
      }
      b.addEventListener("click", (e) => {
        if (m) onEdit(rotate() || e.shiftKey ? rotateModule(text, m.id) : removeModule(text, m.id));
        else onEdit(addModule(text, x, y));
      });
      cells.push(b);
    }
  }
  host.style.gridTemplateColumns = `repeat(${x1 - x0 + 1}, 1.6em)`;
  host.replaceChildren(...cells);
}
