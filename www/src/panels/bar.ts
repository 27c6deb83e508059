// The bar over the view: the robot picker, the primitives (buttons and arrow keys), pause,
// the follow camera and the link to what is shown.
import { $, type App } from "../app";
import { PROTOCOL_VERSION, type Primitive } from "../protocol";

const KEYS: Record<string, Primitive> = { ArrowUp: "forward", ArrowDown: "backward", ArrowLeft: "left", ArrowRight: "right" };

export function barPanel(app: App) {
  const { state, view } = app;
  const picker = $<HTMLSelectElement>("robot");
  app.listen((m) => {
    if (m.type === "ready") {
      picker.replaceChildren(
        ...m.robots.map((n) => {
          const o = document.createElement("option");
          o.value = o.textContent = n;
          return o;
        }),
      );
      picker.value = state.robot;
      void app.restoreGait().then(() => app.load());
    } else if (m.type === "loaded") {
      for (const b of document.querySelectorAll<HTMLButtonElement>("[data-primitive]")) b.disabled = !m.robot.primitives.includes(b.dataset.primitive!);
      app.setPrimitive(state.primitive);
    }
  });
  picker.addEventListener("change", () => {
    state.robot = picker.value;
    state.robotText = null;
    state.failures.clear();
    app.syncUrl();
    void app.restoreGait().then(() => app.load());
  });
  for (const b of document.querySelectorAll<HTMLButtonElement>("[data-primitive]")) b.addEventListener("click", () => app.setPrimitive(b.dataset.primitive as Primitive));
  window.addEventListener("keydown", (e) => {
    // The arrow keys are the focused control's first (a select's options, a field's caret, a
    // widget's own keys); only on the page, the view or a plain button do they choose a primitive.
    const t = e.target;
    if (e.defaultPrevented || e.altKey || e.ctrlKey || e.metaKey) return;
    if (t instanceof HTMLSelectElement || t instanceof HTMLTextAreaElement || t instanceof HTMLInputElement) return;
    if (t instanceof HTMLElement && (t.isContentEditable || t.closest('[role="tablist"], [role="listbox"], [role="slider"], [role="menu"], [role="radiogroup"], dialog'))) return;
    const p = KEYS[e.key];
    if (!p) return;
    e.preventDefault();
    // A primitive the robot does not have (a line-shaped robot's left and right) is not chosen.
    if (document.querySelector<HTMLButtonElement>(`[data-primitive="${p}"]`)?.disabled) return;
    app.setPrimitive(p);
  });
  $("pause").addEventListener("click", () => {
    app.paused = !app.paused;
    $("pause").textContent = app.paused ? "run" : "pause";
    app.send({ v: PROTOCOL_VERSION, type: "pause", paused: app.paused });
  });
  const follow = $<HTMLInputElement>("follow");
  follow.addEventListener("change", () => (view.follow = follow.checked));
  // Orbiting or panning the camera by hand stops following; a click (choosing a module, a
  // goal) or the wheel does not.
  let down: [number, number] | null = null;
  const canvas = view.renderer.domElement;
  canvas.addEventListener("pointerdown", (e) => (down = [e.clientX, e.clientY]));
  canvas.addEventListener("pointermove", (e) => {
    if (down && follow.checked && Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) {
      follow.checked = false;
      view.follow = false;
    }
  });
  canvas.addEventListener("pointerup", () => (down = null));
  let copied = 0;
  $("copy-link").addEventListener("click", () => {
    void navigator.clipboard?.writeText(location.href).then(
      () => {
        // "copied" for a moment, then the button says what it does again.
        $("copy-link").textContent = "copied";
        clearTimeout(copied);
        copied = window.setTimeout(() => ($("copy-link").textContent = "copy link"), 1500);
      },
      () => app.showError("the clipboard is not available here; copy the address bar"),
    );
  });
}
