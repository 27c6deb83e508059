// A lesson's step (?lesson=NAME&step=N): its caption over the panels (and in an embed's
// overlay), links to the previous and next steps (each a full URL state, so a teacher can link
// to or embed any step), the fields the step fills, and the panel it is about.
import { $, type App } from "../app";
import { LESSONS, lessonStep } from "../lessons";
import { writeState, type AppState } from "../state";

/** The layout with the panels under the view, not beside it (as style.css says). */
const ONE_COLUMN = "(max-width: 700px)";

/** The address of step `n` (1-based) of `lesson`, as an embed or not. */
export function stepUrl(lesson: string, n: number, embed: boolean): string {
  const step = LESSONS[lesson].steps[n - 1];
  const s: AppState = {
    robot: step.robot,
    robotText: null,
    robotFile: "robot.robot",
    failures: new Map(step.failures),
    failAtS: 0,
    primitive: step.primitive,
    seed: 0,
    lesson,
    step: n,
    goto: null,
  };
  return `${location.pathname}${writeState(s, embed)}`;
}

export function lessonPanel(app: App, embed: boolean) {
  const { state } = app;
  const at = lessonStep(state.lesson, state.step);
  if (!at || !state.lesson) return;
  const name = state.lesson;
  const { lesson, step, n } = at;
  const box = $(embed ? "embed-lesson" : "lesson");
  box.hidden = false;
  const h = document.createElement(embed ? "strong" : "h2");
  h.textContent = `${lesson.title} · step ${n} of ${lesson.steps.length}: ${step.title}`;
  const p = document.createElement("p");
  p.className = "lesson-caption";
  p.textContent = (embed ? step.embedCaption : undefined) ?? step.caption;
  const nav = document.createElement("p");
  nav.className = "lesson-nav";
  const link = (text: string, href: string, label: string) => {
    const a = document.createElement("a");
    a.href = href;
    a.textContent = text;
    a.setAttribute("aria-label", label);
    return a;
  };
  if (n > 1) nav.append(link(`← ${lesson.steps[n - 2].title}`, stepUrl(name, n - 1, embed), `previous step: ${lesson.steps[n - 2].title}`), " ");
  if (n < lesson.steps.length) nav.append(link(`${lesson.steps[n].title} →`, stepUrl(name, n + 1, embed), `next step: ${lesson.steps[n].title}`));
  else nav.append(link("the results page →", "./results.html", "next: the results page"));
  box.replaceChildren(h, p, nav);
  // A lesson numbers every module in the view, embedded or not: its captions name them.
  app.view.setLabels(true);
  const all = document.getElementById("show-labels") as HTMLInputElement | null;
  if (all) all.checked = true;
  for (const [id, v] of Object.entries(step.fields ?? {})) {
    const input = document.getElementById(id) as HTMLInputElement | null;
    if (input) input.value = String(v);
  }
  if (step.panel && !embed) {
    const panel = $(step.panel);
    panel.classList.add("lesson-focus");
    const heading = panel.querySelector("h2")?.firstChild?.textContent?.trim() ?? "the panel";
    nav.append(" ", link(`↓ ${heading}`, `#${step.panel}`, `go to the panel: ${heading}`));
    // Once the page is laid out. Side by side, the panels scroll in their own column under the
    // step (sticky at its top): the panel comes into view just below the step. In one column (a
    // phone: the view first, then the step, then the panels, the page scrolling) scrolling to
    // the panel would leave the step behind: the step stays in view, its link leads on.
    requestAnimationFrame(() => {
      if (matchMedia(ONE_COLUMN).matches) return;
      panel.style.scrollMarginTop = `${box.offsetHeight + 12}px`;
      panel.scrollIntoView({ block: "start" });
    });
  }
  if (!embed) {
    const leave = { ...state, failures: new Map(state.failures), lesson: null };
    const out = link("leave the lesson", `${location.pathname}${writeState(leave, false)}`, "leave the lesson");
    out.className = "leave";
    nav.append(" ", out);
  }
}
