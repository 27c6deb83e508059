// A pool of evaluation workers, one wasm instance each. Tasks are independent; results come
// back in task order whatever worker ran them, so a run's numbers do not depend on the pool's
// size or timing. A worker that crashes is replaced and its task sent again; a task that crashes
// a second worker fails the batch, so a task that always crashes cannot loop.
import { isCurrent, PROTOCOL_VERSION, type FromEval, type PoolTask, type ToEval, type WireState } from "./protocol";

/** A gait vector to score. */
export interface Task {
  problem: string;
  candidate: Float64Array;
}

type Result = [number, number, number] | WireState | null;

interface Slot {
  worker: Worker;
  /** The task it is running: index into the current batch. */
  busy: number | null;
}

export class PoolCancelled extends Error {
  constructor() {
    super("cancelled");
  }
}

export class WorkerPool {
  private slots: Slot[] = [];
  private queue: number[] = [];
  private batch: PoolTask[] = [];
  private results: (Result | undefined)[] = [];
  private pending = 0;
  private settle: { resolve: (r: Result[]) => void; reject: (e: Error) => void } | null = null;
  private taskBase = 0;
  /** Workers replaced after a crash, for the record. */
  restarts = 0;
  /** Tasks sent to workers so far (every batch). */
  dispatched = 0;
  /** For tests: the task that gets this dispatch goes out broken (no job), which throws in the
   * worker outside the core's answers, an uncaught error as a wasm trap is; `crashTimes` times. */
  private crashAtDispatch: number | null = null;
  private crashTimes = 1;
  private crashTask: { task: number; left: number } | null = null;
  /** Workers each task of the current batch has crashed. */
  private crashes = new Map<number, number>();

  constructor(readonly size: number, private readonly spawn: () => Worker) {
    for (let i = 0; i < size; i++) this.slots.push(this.start(i));
  }

  /** For tests: crash the worker that gets the n-th task from now (see `crashAtDispatch`), and
   * the ones that get the same task again, `times` times in a row. */
  crashAtTask(n: number, times = 1) {
    this.crashAtDispatch = this.dispatched + n;
    this.crashTimes = times;
  }

  /** Default size: one worker per core the browser reports. */
  static defaultSize(): number {
    return Math.max(1, navigator.hardwareConcurrency || 2);
  }

  private start(i: number): Slot {
    const worker = this.spawn();
    const slot: Slot = { worker, busy: null };
    worker.onmessage = (e: MessageEvent<FromEval>) => this.onMessage(i, e.data);
    // An uncaught error or a wasm trap in the worker: replace it and run its task again.
    worker.onerror = (e) => {
      e.preventDefault();
      this.crashed(i, e.message);
    };
    return slot;
  }

  private onMessage(i: number, m: FromEval) {
    if (!isCurrent(m)) return this.fail(new Error(`pool worker speaks protocol ${String(m.v)}`));
    const slot = this.slots[i];
    switch (m.type) {
      case "ready":
        this.feed();
        break;
      case "done": {
        const t = m.task - this.taskBase;
        if (slot.busy === null || t !== slot.busy) return; // from a cancelled batch
        slot.busy = null;
        if (this.results[t] === undefined) {
          this.results[t] = m.result;
          this.pending--;
        }
        if (this.pending === 0) this.finish();
        else this.feed();
        break;
      }
      case "error":
        // The core refused the task (a bad problem): that is an answer, not a crash.
        this.fail(new Error(m.message));
        break;
    }
  }

  /** Worker `i` crashed: terminate it and start a new one; its task runs again, unless that task
   * has now crashed two workers, which fails the batch. */
  private crashed(i: number, message: string) {
    const old = this.slots[i];
    old.worker.terminate();
    this.restarts++;
    this.slots[i] = this.start(i);
    const t = old.busy;
    if (t === null || this.results[t] !== undefined) return;
    const n = (this.crashes.get(t) ?? 0) + 1;
    this.crashes.set(t, n);
    if (n >= 2) return this.fail(new Error(`task ${t + 1} of ${this.batch.length} crashed two workers (${message}); the run stops here`));
    this.queue.unshift(t);
  }

  private feed(): void {
    for (const slot of this.slots) {
      if (slot.busy !== null || this.queue.length === 0) continue;
      const t = this.queue.shift()!;
      slot.busy = t;
      if (++this.dispatched === this.crashAtDispatch) {
        this.crashAtDispatch = null;
        this.crashTask = { task: this.taskBase + t, left: this.crashTimes };
      }
      const broken = this.crashTask?.task === this.taskBase + t && this.crashTask.left-- > 0;
      const job = broken ? (null as unknown as PoolTask) : this.batch[t];
      const m: ToEval = { v: PROTOCOL_VERSION, type: "task", task: this.taskBase + t, job };
      slot.worker.postMessage(m);
    }
  }

  private finish() {
    const s = this.settle;
    this.settle = null;
    s?.resolve(this.results as Result[]);
  }

  private fail(e: Error) {
    const s = this.settle;
    this.settle = null;
    this.queue = [];
    for (const slot of this.slots) slot.busy = null;
    s?.reject(e);
  }

  /** Score a batch of gait vectors; results in task order. One batch at a time. */
  run(tasks: Task[]): Promise<[number, number, number][]> {
    return this.runTasks(tasks.map((t) => ({ kind: "evaluate" as const, ...t }))) as Promise<[number, number, number][]>;
  }

  /** Simulate primitives of a plan from one snapshot; states (null: diverged) in task order. */
  propagate(problem: string, snapshot: Uint8Array, primitives: number[]): Promise<(WireState | null)[]> {
    return this.runTasks(primitives.map((primitive) => ({ kind: "propagate" as const, problem, primitive, snapshot }))) as Promise<(WireState | null)[]>;
  }

  /** Run a batch of tasks; results in task order. One batch at a time. */
  runTasks(tasks: PoolTask[]): Promise<Result[]> {
    if (this.settle) return Promise.reject(new Error("the pool is already running a batch"));
    this.taskBase += this.batch.length + 1;
    this.batch = tasks;
    this.results = new Array(tasks.length).fill(undefined);
    this.crashes.clear();
    this.pending = tasks.length;
    this.queue = tasks.map((_, i) => i);
    return new Promise((resolve, reject) => {
      this.settle = { resolve, reject };
      if (tasks.length === 0) this.finish();
      else this.feed();
    });
  }

  /** Drop the current batch; its promise rejects with PoolCancelled. */
  cancel() {
    this.fail(new PoolCancelled());
  }

  terminate() {
    for (const s of this.slots) s.worker.terminate();
    this.slots = [];
  }
}
