// Sharing what is shown: the "share / embed" dialog (the link and an iframe snippet for the
// current state, edited robots included) and an embed's own controls (?embed=1): primitive
// buttons, heal, a legend, and a link that opens the same state in the full app.
import { $, type App } from "../app";

/** The iframe snippet for a course page: the embed's address at the size asked for. */
export function embedSnippet(url: string, width: number, height: number, robot: string): string {
  const esc = (t: string) => t.replace(/&/g, "&amp;").replace(/"/g, "&quot;").replace(/</g, "&lt;");
  return `<iframe src="${esc(url)}" width="${width}" height="${height}" title="CoSMO Lab: the ${esc(robot)} robot" loading="lazy" allow="clipboard-write; fullscreen" allowfullscreen style="border: 0"></iframe>`;
}

export function sharePanel(app: App, embed: boolean) {
  const dialog = $<HTMLDialogElement>("share-dialog");
  const link = $<HTMLInputElement>("share-link");
  const snippet = $<HTMLTextAreaElement>("share-snippet");
  const width = $<HTMLInputElement>("share-width");
  const height = $<HTMLInputElement>("share-height");
  const said = $("share-said");
  const size = (input: HTMLInputElement, fallback: number) => {
    const v = Math.round(Number(input.value));
    return Number.isFinite(v) && v >= Number(input.min) && v <= Number(input.max) ? v : fallback;
  };
  const fill = () => {
    link.value = app.linkTo(false);
    const e = app.linkTo(true);
    snippet.value = embedSnippet(e, size(width, 800), size(height, 500), app.state.robotText !== null ? app.state.robotFile : app.state.robot);
    $<HTMLAnchorElement>("share-embed").href = e;
    for (const a of document.querySelectorAll<HTMLAnchorElement>("[data-app-link]")) a.href = app.linkTo(false);
  };
  app.onUrl(fill);
  fill();
  for (const i of [width, height]) i.addEventListener("input", fill);
  const copy = (text: string, what: string) =>
    void navigator.clipboard?.writeText(text).then(
      () => (said.textContent = `${what} copied`),
      () => (said.textContent = `the clipboard is not available here: select the ${what} and copy it`),
    );
  $("share").addEventListener("click", () => {
    fill();
    said.textContent = "";
    dialog.showModal();
    link.select();
  });
  $("share-copy-link").addEventListener("click", () => copy(link.value, "link"));
  $("share-copy-snippet").addEventListener("click", () => copy(snippet.value, "snippet"));
  $("share-close").addEventListener("click", () => dialog.close());

  // An embed: its controls over the view.
  $("embed-overlay").hidden = !embed;
  $("embed-heal").addEventListener("click", () => $("heal").click());
  // Back to the robot framed in the view (after turning it away), and the embed full screen.
  $("embed-reset").addEventListener("click", () => {
    app.view.resetView();
    const follow = document.getElementById("follow") as HTMLInputElement | null;
    if (follow) follow.checked = true;
  });
  const full = $<HTMLButtonElement>("embed-full");
  // A page that embeds without allowing it (no `allow="fullscreen"`) gets no button that fails.
  full.hidden = !document.fullscreenEnabled;
  full.addEventListener("click", () => {
    if (document.fullscreenElement) void document.exitFullscreen();
    else void document.documentElement.requestFullscreen();
  });
  document.addEventListener("fullscreenchange", () => (full.textContent = document.fullscreenElement ? "exit full screen" : "full screen"));
}
