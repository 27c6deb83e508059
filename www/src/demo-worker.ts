// The teaching demos' worker: one wasm instance answering calls to the core's demo functions,
// so the page only draws.
import init, { ackleyGrid, basicRrt, diffDrive, mapAddObstacle, mapSetGoal, mapSetStart, mapSketch, psoAckley, shippedMapText } from "../pkg-full/cosmo.js";
import { isCurrent, PROTOCOL_VERSION, type FromDemo, type ToDemo } from "./protocol";

const post = (m: FromDemo) => (self as unknown as Worker).postMessage(m);
const FNS = { basicRrt, diffDrive, psoAckley, ackleyGrid, shippedMapText, mapSketch, mapSetStart, mapSetGoal, mapAddObstacle } as unknown as Record<string, (...a: unknown[]) => unknown>;
const ready = init();

self.onmessage = async (e: MessageEvent<ToDemo>) => {
  const m = e.data;
  if (!isCurrent(m)) return;
  try {
    await ready;
    const f = FNS[m.fn];
    if (!f) throw new Error(`no demo function ${m.fn}`);
    post({ v: PROTOCOL_VERSION, type: "result", id: m.id, value: f(...m.args) });
  } catch (err) {
    post({ v: PROTOCOL_VERSION, type: "error", id: m.id, message: err instanceof Error ? err.message : String(err) });
  }
};
ready.then(() => post({ v: PROTOCOL_VERSION, type: "ready" }));
