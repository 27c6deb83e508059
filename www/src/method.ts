// The method page: docs/method.md (the repository's account of the method, section by section)
// rendered with `marked` at build time's import and shown in the page, so the app's equation
// and algorithm labels (E2.2, A5, §6.3) link into it: every heading gets an id per label in
// it (method.html#A5 is §8, "Recovery (A5)"), and links to other docs of the repository, which
// the app does not ship, become their repository paths.
import { marked } from "marked";
import text from "../../docs/method.md?raw";

const article = document.getElementById("method")!;
// Our own file, from the build: trusted, not user input.
article.innerHTML = await marked.parse(text);
for (const h of article.querySelectorAll<HTMLHeadingElement>("h1, h2, h3")) {
  const labels = h.textContent?.match(/§\d+(\.\d+)?|\bE\d\.\d+\b|\bA\d\b/g) ?? [];
  for (const [i, label] of labels.entries()) {
    const id = label.replace("§", "s");
    if (document.getElementById(id)) continue; // a label's first heading is its home
    if (i === 0 && !h.id) h.id = id;
    else {
      const anchor = document.createElement("span");
      anchor.id = id;
      h.prepend(anchor);
    }
  }
}
for (const a of article.querySelectorAll<HTMLAnchorElement>('a[href$=".md"]')) {
  const path = `docs/${a.getAttribute("href")}`;
  const span = document.createElement("span");
  span.textContent = `${a.textContent} (${path} in the repository)`;
  a.replaceWith(span);
}
// Opened at a label (method.html#A5): go there now that it exists.
if (location.hash) document.getElementById(decodeURIComponent(location.hash.slice(1)))?.scrollIntoView();
