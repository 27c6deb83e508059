// What the URL holds (share and embed): robot, failures, when they happen, primitive, seed.
// Parsing never trusts the URL: unknown or malformed values fall back to the defaults.
import type { Primitive } from "./protocol";

export interface AppState {
  robot: string;
  /** A robot file's text when the user loaded or edited one (not kept in the URL). */
  robotText: string | null;
  robotFile: string;
  failures: Map<number, "fix" | "free">;
  failAtS: number;
  primitive: Primitive;
  seed: number;
}

const PRIMITIVES: Primitive[] = ["forward", "backward", "left", "right"];

export function readState(search: string): AppState {
  const q = new URLSearchParams(search);
  const failures = new Map<number, "fix" | "free">();
  for (const part of (q.get("fail") ?? "").split(",")) {
    const m = /^(\d{1,2}):(fix|free)$/.exec(part.trim());
    if (m) failures.set(Number(m[1]), m[2] as "fix" | "free");
  }
  const at = Number(q.get("at") ?? 0);
  const seed = Number(q.get("seed") ?? 0);
  const robot = q.get("robot") ?? "cross";
  return {
    robot: /^[a-z0-9-]{1,40}$/.test(robot) ? robot : "cross",
    robotText: null,
    robotFile: "robot.robot",
    failures,
    failAtS: Number.isFinite(at) && at >= 0 && at <= 3600 ? at : 0,
    primitive: PRIMITIVES.includes(q.get("primitive") as Primitive) ? (q.get("primitive") as Primitive) : "forward",
    seed: Number.isSafeInteger(seed) && seed >= 0 ? seed : 0,
  };
}

export function writeState(s: AppState): string {
  const q = new URLSearchParams();
  q.set("robot", s.robot);
  const fail = [...s.failures.entries()].sort((a, b) => a[0] - b[0]).map(([m, k]) => `${m}:${k}`).join(",");
  if (fail) q.set("fail", fail);
  if (s.failAtS) q.set("at", String(s.failAtS));
  q.set("primitive", s.primitive);
  if (s.seed) q.set("seed", String(s.seed));
  const embed = new URLSearchParams(location.search).get("embed");
  if (embed) q.set("embed", embed);
  return `?${q.toString()}`;
}
