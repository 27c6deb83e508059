// The Hinges panel: one module's commanded and actual hinge angle over time (the live robot's,
// or a route's while the Go to panel walks one, with the break and the detector's alarm marked).
import { $, type App } from "../app";
import { HingePlot } from "../plots";
import type { GotoHooks } from "./goto";

export function hingesPanel(app: App) {
  const plot = new HingePlot($("hinge-plot"));
  const sel = $<HTMLSelectElement>("hinge-module");
  const module = () => Number(sel.value) || 0;
  app.listen((m) => {
    if (m.type === "frame") {
      const h = module();
      plot.push(m.time, m.hinges[2 * h], m.hinges[2 * h + 1]);
    } else if (m.type === "loaded") {
      const keep = sel.value;
      sel.replaceChildren(
        ...Array.from({ length: m.robot.modules }, (_, i) => {
          const o = document.createElement("option");
          o.value = o.textContent = String(i);
          return o;
        }),
      );
      // The module watched stays if the new robot has it; else (and on the first load) module 0.
      sel.value = keep !== "" && Number(keep) < m.robot.modules ? keep : "0";
      plot.clear();
    }
  });
  sel.addEventListener("change", () => plot.restartTrace());
  $("hinge-svg").addEventListener("click", () => plot.download("svg", module(), app.stem()));
  $("hinge-png").addEventListener("click", () => plot.download("png", module(), app.stem()));
  /** The Go to panel's route feeds the plot while it walks. */
  let fed = 0;
  const route: GotoHooks = {
    hinges: (t, h) => {
      fed++;
      const m = module();
      plot.push(t, h[2 * m], h[2 * m + 1]);
    },
    watch: (m) => {
      if (String(m) === sel.value) return;
      sel.value = String(m);
      plot.restartTrace();
    },
    mark: (t, text) => plot.mark(t, text),
    restart: () => plot.clear(),
  };
  return {
    draw: () => plot.draw(),
    /** Samples the route has fed (the render loop redraws on news). */
    fed: () => fed,
    route,
    marks: () => plot.marks.map((m) => ({ ...m })),
  };
}
