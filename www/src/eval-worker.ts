// A pool worker: one wasm instance scoring gait vectors (A3) for the learner on the page, and
// simulating plan primitives from snapshot bytes (A4) for the planner on the page.
import init, { Evaluator } from "../pkg/cosmo.js";
import { isCurrent, PROTOCOL_VERSION, type FromEval, type ToEval, type WireState } from "./protocol";

const post = (m: FromEval, transfer: Transferable[] = []) => (self as unknown as Worker).postMessage(m, transfer);

/** Built objects by problem text (a run has one problem per primitive, a plan one), the most
 * recent few kept. */
class Cache<T extends { free(): void }> {
  private map = new Map<string, T>();
  constructor(private readonly make: (problem: string) => T) {}
  get(problem: string): T {
    let v = this.map.get(problem);
    if (!v) {
      if (this.map.size >= 8) {
        for (const old of this.map.values()) old.free();
        this.map.clear();
      }
      v = this.make(problem);
      this.map.set(problem, v);
    }
    return v;
  }
}

const evaluators = new Cache((p) => new Evaluator(p));
const ready = init();
// Planning needs the full build (snapshots as bytes): loaded with the first plan task.
type Full = typeof import("../pkg-full/cosmo.js");
let full: Promise<{ core: Full; planners: Cache<InstanceType<Full["PlanWorker"]>> }> | null = null;
const loadFull = () =>
  (full ??= import("../pkg-full/cosmo.js").then(async (core) => {
    await core.default();
    return { core, planners: new Cache((p) => new core.PlanWorker(p)) };
  }));

self.onmessage = async (e: MessageEvent<ToEval>) => {
  const m = e.data;
  if (!isCurrent(m)) {
    post({ v: PROTOCOL_VERSION, type: "error", task: null, message: `protocol version ${String((m as { v?: unknown }).v)}, expected ${PROTOCOL_VERSION}` });
    return;
  }
  try {
    await ready;
    const job = m.job;
    if (job.kind === "evaluate") {
      const s = evaluators.get(job.problem).evaluate(job.candidate);
      post({ v: PROTOCOL_VERSION, type: "done", task: m.task, result: [s[0], s[1], s[2]] });
    } else {
      const { planners } = await loadFull();
      const state = planners.get(job.problem).propagate(job.snapshot, job.primitive) as WireState | null;
      post({ v: PROTOCOL_VERSION, type: "done", task: m.task, result: state }, state ? [state.snapshot.buffer as ArrayBuffer] : []);
    }
  } catch (err) {
    // The core's refusals (a bad problem) come as plain Errors (wasm-bindgen's JsError): an answer.
    // Anything else is a crash: a wasm trap (a panic in the core, after which this instance is
    // not to be trusted) or a fault of this script. Thrown out of the handler, it reaches the
    // pool's onerror, which replaces this worker and sends the task again.
    if (err instanceof Error && err.constructor === Error) post({ v: PROTOCOL_VERSION, type: "error", task: m.task, message: err.message });
    else
      setTimeout(() => {
        throw err;
      });
  }
};

ready.then(() => post({ v: PROTOCOL_VERSION, type: "ready" }), (err) =>
  post({ v: PROTOCOL_VERSION, type: "error", task: null, message: String(err) }));
