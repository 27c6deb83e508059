// The page's plots (uPlot): learning convergence (best and mean fitness per iteration, per
// primitive) and one hinge's commanded and actual angle over the last seconds.
import uPlot from "uplot";
import { downloadUplot, uplotSvg } from "./export";

const COLOURS: Record<string, string> = { forward: "#3d7bd9", backward: "#d9453d", left: "#2f9e5b", right: "#a35cc7" };

export class ConvergencePlot {
  private plot: uPlot | null = null;
  private series: { primitive: string; best: number[]; mean: number[] }[] = [];
  /** The iteration axis's tick labels as last drawn (tests read them). */
  xTicks: string[] = [];

  constructor(private readonly host: HTMLElement) {}

  reset(primitives: string[]) {
    this.series = primitives.map((primitive) => ({ primitive, best: [], mean: [] }));
    this.plot?.destroy();
    const width = this.host.clientWidth || 300;
    this.plot = new uPlot(
      {
        width,
        height: 180,
        title: "fitness (units) per iteration",
        scales: { x: { time: false } },
        // Iterations are whole: ticks only at whole steps.
        axes: [{ label: "iteration", incrs: [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000], values: (_u, splits) => (this.xTicks = splits.map((v) => String(v))) }, {}],
        // Whenever uPlot sets the legend off the plot (new data, the cursor leaving): latest values.
        hooks: { setLegend: [() => this.showLast()] },
        series: [
          {},
          ...this.series.flatMap((s) => [
            { label: `${s.primitive} best`, stroke: COLOURS[s.primitive], width: 2 },
            { label: `${s.primitive} mean`, stroke: COLOURS[s.primitive], dash: [4, 4], width: 1 },
          ]),
        ],
      },
      this.data(),
      this.host,
    );
  }

  /** Add an iteration. Diverged means (−1000) are clipped to keep the scale readable. */
  push(primitive: string, best: number, mean: number) {
    const s = this.series.find((x) => x.primitive === primitive);
    if (!s) return;
    s.best.push(best);
    s.mean.push(Math.max(mean, -5));
    this.plot?.setData(this.data());
  }

  /** Off the plot (no cursor), the legend shows each series' latest value instead of "--". */
  private showLast() {
    const u = this.plot;
    if (!u || u.cursor.idx != null) return;
    const last = (v: number[]) => (v.length > 0 ? v.length - 1 : null);
    // (Not fired again: this runs from the setLegend hook.)
    u.setLegend({ idxs: [u.data[0].length - 1, ...this.series.flatMap((s) => [last(s.best), last(s.mean)])] }, false);
  }

  private data(): uPlot.AlignedData {
    const n = Math.max(1, ...this.series.map((s) => s.best.length));
    const x = Array.from({ length: n }, (_, i) => i + 1);
    const col = (v: number[]) => x.map((_, i) => (i < v.length ? v[i] : null));
    return [x, ...this.series.flatMap((s) => [col(s.best), col(s.mean)])] as uPlot.AlignedData;
  }

  /** Save the plot as `STEM-convergence.svg` (or .png). */
  download(kind: "svg" | "png", stem: string) {
    if (this.plot) void downloadUplot(this.plot, kind, `${stem}-convergence`, "fitness (units) per iteration", "iteration", "fitness (units)");
  }

  /** The SVG export's text (tests read it). */
  svg(): string | null {
    return this.plot && uplotSvg(this.plot, "fitness (units) per iteration", "iteration", "fitness (units)");
  }

  /** Points drawn so far (tests read it). */
  points(): number {
    return this.series.reduce((a, s) => a + s.best.length, 0);
  }
}

export class HingePlot {
  private plot: uPlot;
  private t: number[] = [];
  private actual: number[] = [];
  private commanded: number[] = [];
  private last = -1;
  /** Events marked on the plot (a failure, the detector's alarm): a vertical line and its text. */
  marks: { t: number; text: string }[] = [];

  constructor(host: HTMLElement, private readonly windowS = 8) {
    this.plot = new uPlot(
      {
        width: host.clientWidth || 300,
        height: 140,
        hooks: {
          draw: [
            (u) => {
              const ctx = u.ctx;
              const { top, height } = u.bbox;
              ctx.save();
              ctx.strokeStyle = ctx.fillStyle = "#d91a8c";
              ctx.lineWidth = 2 * devicePixelRatio;
              ctx.font = `${11 * devicePixelRatio}px sans-serif`;
              this.marks.forEach((m, i) => {
                const x = u.valToPos(m.t, "x", true);
                if (!(x >= u.bbox.left && x <= u.bbox.left + u.bbox.width)) return;
                ctx.beginPath();
                ctx.moveTo(x, top);
                ctx.lineTo(x, top + height);
                ctx.stroke();
                ctx.fillText(m.text, x + 3 * devicePixelRatio, top + (12 + 12 * (i % 2)) * devicePixelRatio);
              });
              ctx.restore();
            },
          ],
        },
        scales: { x: { time: false }, y: { range: [-1.7, 1.7] } },
        axes: [{ label: "s" }, { label: "rad" }],
        series: [
          {},
          { label: "actual", stroke: "#3d7bd9", width: 2 },
          { label: "commanded", stroke: "#1d2330", dash: [5, 4], width: 1 },
        ],
      },
      [[], [], []],
      host,
    );
  }

  clear() {
    this.marks = [];
    this.t = [];
    this.actual = [];
    this.commanded = [];
    this.last = -1;
  }

  /** Mark an event at time `t` (s). */
  mark(t: number, text: string) {
    this.marks.push({ t, text });
  }

  /** Forget the samples, keep the marks (another module's trace from now on). */
  restartTrace() {
    this.t = [];
    this.actual = [];
    this.commanded = [];
    this.last = -1;
  }

  push(time: number, actual: number, commanded: number) {
    if (time < this.last) this.clear(); // a new run
    if (time === this.last) return;
    this.last = time;
    this.t.push(time);
    this.actual.push(actual);
    this.commanded.push(commanded);
    while (this.t.length && this.t[0] < time - this.windowS) {
      this.t.shift();
      this.actual.shift();
      this.commanded.shift();
    }
  }

  draw() {
    this.plot.setData([this.t, this.actual, this.commanded]);
  }

  /** Download as SVG or PNG. */
  /** Save the plot as `STEM-hinge-M.svg` (or .png). */
  download(kind: "svg" | "png", module: number, stem: string) {
    void downloadUplot(this.plot, kind, `${stem}-hinge-${module}`, `hinge of module ${module}: actual and commanded angle`, "time (s)", "angle (rad)");
  }
}
