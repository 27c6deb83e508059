// The grid editor: the robot file's modules on the ground layer (z = 0) as a grid of cells.
// Clicking an empty cell adds a module, clicking a module removes it, and in "rotate" mode (or
// with shift) a click turns its hinge to the next orientation. The core reads the module lines
// (even of a file that is not yet a valid robot) and makes every edit, as an edit of the text
// that keeps comments and the rest of the file; the page only draws cells and reports clicks.
import type { GridEdit, ModuleLine } from "./protocol";

/** What each orientation's hinge looks like from above. */
const GLYPH: Record<string, string> = { "pitch-y": "↕", "pitch-x": "↔", rolled: "⟳", "rolled-y": "⟲" };

/** Draw the grid of `modules` into `host`; `onEdit` gets the edit a click asks for. */
export function drawGrid(host: HTMLElement, modules: ModuleLine[], rotate: () => boolean, onEdit: (edit: GridEdit) => void) {
  const mods = modules.filter((m) => m.z === 0);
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
        b.setAttribute("aria-label", `module ${m.id} at (${x}, ${y}), ${m.orientation}`);
        b.dataset.id = m.id;
      } else {
        b.title = `(${x}, ${y}): click to add a module`;
        b.setAttribute("aria-label", `empty cell (${x}, ${y})`);
      }
      b.addEventListener("click", (e) => {
        if (m) onEdit(rotate() || e.shiftKey ? { op: "rotate", id: m.id } : { op: "remove", id: m.id });
        else onEdit({ op: "add", x, y });
      });
      cells.push(b);
    }
  }
  host.style.gridTemplateColumns = `repeat(${x1 - x0 + 1}, 1.6em)`;
  host.replaceChildren(...cells);
}
