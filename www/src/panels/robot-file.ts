// The Robot file panel: the editor checks as the user types (the core reads the text and says
// where it is wrong), the grid draws the module lines the core reads and asks the core for its
// edits; files load by picker or drag and drop.
import { $, type App } from "../app";
import { drawGrid } from "../grid-editor";
import { PROTOCOL_VERSION } from "../protocol";

export function robotFilePanel(app: App) {
  const { state } = app;
  const editor = $<HTMLTextAreaElement>("editor");
  let checkTimer = 0;
  /** Apply the editor's text as soon as it is valid (grid edits do). */
  let applyWhenValid = false;
  const check = () => app.send({ v: PROTOCOL_VERSION, type: "check", text: editor.value, file: state.robotFile });
  const use = (text: string, file: string) => {
    editor.value = text;
    app.loadRobotText(text, file);
  };
  app.listen((m) => {
    if (m.type === "loaded") {
      editor.value = m.robot.text;
      check();
    } else if (m.type === "checked") {
      if (m.text !== editor.value) return; // the user typed on: its own check follows
      editor.classList.toggle("invalid", m.error !== null);
      $("editor-error").textContent = m.error ? `line ${m.error.line}: ${m.error.message}` : "";
      $<HTMLButtonElement>("apply").disabled = m.error !== null || editor.value === app.robot?.text;
      drawGrid($("grid"), m.modules, () => $<HTMLInputElement>("grid-rotate").checked, (edit) =>
        app.send({ v: PROTOCOL_VERSION, type: "edit", text: editor.value, edit }),
      );
      // The module the error is about (a cell taken twice, a module nothing docks to) is marked
      // in the grid, not drawn as a healthy part of the robot.
      const wrong = m.error && m.modules.find((q) => q.line === m.error!.line);
      if (wrong) {
        const cell = document.querySelector<HTMLElement>(`#grid .cell[data-id="${CSS.escape(wrong.id)}"]`);
        cell?.classList.add("invalid");
        if (cell) {
          cell.title = `${wrong.id}: ${m.error!.message}`;
          cell.setAttribute("aria-label", `module ${wrong.id}, not part of the robot: ${m.error!.message}`);
        }
      }
      if (applyWhenValid && m.error === null && editor.value !== app.robot?.text) {
        applyWhenValid = false;
        use(editor.value, state.robotFile);
      }
    } else if (m.type === "edited") {
      editor.value = m.text;
      applyWhenValid = true;
      check();
    }
  });
  editor.addEventListener("input", () => {
    applyWhenValid = false;
    clearTimeout(checkTimer);
    checkTimer = window.setTimeout(check, 150);
  });
  $("apply").addEventListener("click", () => use(editor.value, state.robotFile));
  const readFile = async (f: File) => {
    // Loading shows the robot if it is valid, else its error at its line (from the worker).
    use(await f.text(), f.name);
    app.send({ v: PROTOCOL_VERSION, type: "check", text: editor.value, file: f.name });
  };
  $<HTMLInputElement>("upload").addEventListener("change", (e) => {
    const f = (e.target as HTMLInputElement).files?.[0];
    if (f) void readFile(f);
  });
  window.addEventListener("dragover", (e) => {
    e.preventDefault();
    document.body.classList.add("dragging");
  });
  window.addEventListener("dragleave", () => document.body.classList.remove("dragging"));
  window.addEventListener("drop", (e) => {
    e.preventDefault();
    document.body.classList.remove("dragging");
    const f = e.dataTransfer?.files[0];
    if (f) void readFile(f);
  });
}
