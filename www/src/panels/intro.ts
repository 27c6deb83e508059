// The introduction: open on a first visit (not in an embed, nor in a lesson, whose captions
// guide), closed once dismissed (kept in this browser), opened again by the help button.
import { $ } from "../app";

const KEY = "cosmo-intro-dismissed";

export function introPanel(inLesson = false) {
  const box = $<HTMLDetailsElement>("intro-box");
  let dismissed = false;
  try {
    dismissed = localStorage.getItem(KEY) === "1";
  } catch {
    // No storage (a sandboxed frame): the introduction opens each time.
  }
  box.open = !dismissed && !inLesson && !document.body.classList.contains("embed");
  $("intro-done").addEventListener("click", () => {
    box.open = false;
    try {
      localStorage.setItem(KEY, "1");
    } catch {
      // nothing kept
    }
  });
  $("help").addEventListener("click", () => {
    box.open = true;
    box.scrollIntoView({ block: "start" });
  });
}
