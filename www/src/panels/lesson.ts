// A lesson's step (?lesson=NAME&step=N): its caption over the panels (and in an embed's
// overlay), links to the previous and next steps (each a full URL state, so a teacher can link
// to or embed any step), the fields the step fills, and the panel it is about.
import { $, type App } from "../app";
import { LESSONS, type LessonStep } from "../lessons";
import { writeState, type AppState } from "../state";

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
  };
  return `${location.pathname}${writeState(s, embed)}`;
}

export function lessonPanel(app: App, embed: boolean) {
  const { state } = app;
  const lesson = state.lesson ? LESSONS[state.lesson] : undefined;
  if (!lesson || !state.lesson) return;
  const name = state.lesson;
  const n = Math.min(state.step, lesson.steps.length);
  const step: LessonStep = lesson.steps[n - 1];
  const box = $(embed ? "embed-lesson" : "lesson");
  box.hidden = false;
  const h = document.createElement(embed ? "strong" : "h2");
  h.textContent = `${lesson.title} · step ${n} of ${lesson.steps.length}: ${step.title}`;
  const p = document.createElement("p");
  p.className = "lesson-caption";
  p.textContent = step.caption;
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
  if (!embed) {
    const leave = { ...state, failures: new Map(state.failures), lesson: null };
    nav.append(" ", link("leave the lesson", `${location.pathname}${writeState(leave, false)}`, "leave the lesson"));
  }
  box.replaceChildren(h, p, nav);
  for (const [id, v] of Object.entries(step.fields ?? {})) {
    const input = document.getElementById(id) as HTMLInputElement | null;
    if (input) input.value = String(v);
  }
  if (step.panel && !embed) {
    const panel = $(step.panel);
    panel.classList.add("lesson-focus");
    // Once the page is laid out: the caption stays at the top, the panel comes into view.
    requestAnimationFrame(() => panel.scrollIntoView({ block: "nearest" }));
  }
}
