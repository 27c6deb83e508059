// A pool worker: one wasm instance scoring gait vectors (A3) for the learner on the page.
import init, { Evaluator } from "../pkg/cosmo.js";
import { isCurrent, PROTOCOL_VERSION, type FromEval, type ToEval } from "./protocol";

const post = (m: FromEval) => (self as unknown as Worker).postMessage(m);
/** Evaluators by problem text; a run has one problem per primitive. */
const evaluators = new Map<string, Evaluator>();
const ready = init();

self.onmessage = async (e: MessageEvent<ToEval>) => {
  const m = e.data;
  if (!isCurrent(m)) {
    post({ v: PROTOCOL_VERSION, type: "error", task: null, message: `protocol version ${String((m as { v?: unknown }).v)}, expected ${PROTOCOL_VERSION}` });
    return;
  }
  try {
    await ready;
    let ev = evaluators.get(m.problem);
    if (!ev) {
      if (evaluators.size >= 8) {
        for (const old of evaluators.values()) old.free();
        evaluators.clear();
      }
      ev = new Evaluator(m.problem);
      evaluators.set(m.problem, ev);
    }
    const s = ev.evaluate(m.candidate);
    post({ v: PROTOCOL_VERSION, type: "evaluated", task: m.task, score: [s[0], s[1], s[2]] });
  } catch (err) {
    post({ v: PROTOCOL_VERSION, type: "error", task: m.task, message: err instanceof Error ? err.message : String(err) });
  }
};

ready.then(() => post({ v: PROTOCOL_VERSION, type: "ready" }), (err) =>
  post({ v: PROTOCOL_VERSION, type: "error", task: null, message: String(err) }));
