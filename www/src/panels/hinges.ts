// The Hinges panel: one module's commanded and actual hinge angle over time.
import { $, type App } from "../app";
import { HingePlot } from "../plots";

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
  $("hinge-svg").addEventListener("click", () => plot.download("svg", module(), app.stem()));
  $("hinge-png").addEventListener("click", () => plot.download("png", module(), app.stem()));
  return { draw: () => plot.draw() };
}
