// What the URL holds (share and embed): robot (a shipped one's name, or an edited robot file's
// text, compressed), failures, when they happen, primitive, seed. Parsing never trusts the URL:
// unknown or malformed values fall back to the defaults. In a lesson's step, what the URL leaves
// out (robot, failures, primitive) is the step's, so a typed `?lesson=cross&step=3` shows the
// step's stuck centre.
import { deflateSync, inflateSync, strFromU8, strToU8 } from "fflate";
import { lessonStep } from "./lessons";
import type { Primitive } from "./protocol";

export interface AppState {
  robot: string;
  /** A robot file's text when the user loaded or edited one (in the URL as `text`, deflated). */
  robotText: string | null;
  robotFile: string;
  failures: Map<number, "fix" | "free">;
  failAtS: number;
  primitive: Primitive;
  seed: number;
  /** A lesson being followed (lessons.ts) and its step, 1-based; null: none. */
  lesson: string | null;
  step: number;
  /** A goal the robot walks to once it is built (the Go to panel; `goto=X,Y` in the URL, or a
   * lesson step's); null: none. */
  goto: [number, number] | null;
}

const PRIMITIVES: Primitive[] = ["forward", "backward", "left", "right"];

/** The longest robot file a URL may carry (its text, inflated): a guard, not a format limit. */
const MAX_URL_ROBOT_BYTES = 256 * 1024;

/** A robot file's text for a URL: deflated, then base64url (the cross's 478 bytes take 314 characters). */
export function encodeRobotText(text: string): string {
  const bytes = deflateSync(strToU8(text), { level: 9 });
  let bin = "";
  for (const b of bytes) bin += String.fromCharCode(b);
  return btoa(bin).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
}

/** The text `encodeRobotText` made, or null if `code` is not one (a URL cut short, edited by hand). */
export function decodeRobotText(code: string): string | null {
  try {
    const bin = atob(code.replace(/-/g, "+").replace(/_/g, "/"));
    const bytes = Uint8Array.from(bin, (c) => c.charCodeAt(0));
    const out = inflateSync(bytes);
    return out.length <= MAX_URL_ROBOT_BYTES ? strFromU8(out) : null;
  } catch {
    return null;
  }
}

export function readState(search: string): AppState {
  const q = new URLSearchParams(search);
  const failures = new Map<number, "fix" | "free">();
  for (const part of (q.get("fail") ?? "").split(",")) {
    const m = /^(\d{1,2}):(fix|free)$/.exec(part.trim());
    if (m) failures.set(Number(m[1]), m[2] as "fix" | "free");
  }
  const at = Number(q.get("at") ?? 0);
  const seed = Number(q.get("seed") ?? 0);
  const code = q.get("text");
  const file = q.get("file") ?? "";
  const lesson = /^[a-z0-9-]{1,40}$/.test(q.get("lesson") ?? "") ? q.get("lesson") : null;
  const step = Math.max(1, Math.min(100, Math.trunc(Number(q.get("step") ?? 1)) || 1));
  const stepShown = lessonStep(lesson, step)?.step;
  const robot = q.get("robot") ?? stepShown?.robot ?? "cross";
  if (!q.has("fail")) for (const [m, k] of stepShown?.failures ?? []) failures.set(m, k);
  const primitive = (q.get("primitive") ?? stepShown?.primitive) as Primitive;
  const goto = (q.get("goto") ?? "").split(",").map(Number);
  const gotoOk = goto.length === 2 && goto.every((v) => Number.isFinite(v) && Math.abs(v) <= 50);
  return {
    robot: /^[a-z0-9-]{1,40}$/.test(robot) ? robot : "cross",
    robotText: code ? decodeRobotText(code) : null,
    robotFile: /^[\w .-]{1,80}$/.test(file) ? file : "robot.robot",
    failures,
    failAtS: Number.isFinite(at) && at >= 0 && at <= 3600 ? at : 0,
    primitive: PRIMITIVES.includes(primitive) ? primitive : "forward",
    seed: Number.isSafeInteger(seed) && seed >= 0 ? seed : 0,
    lesson,
    step,
    goto: gotoOk ? [goto[0], goto[1]] : (stepShown?.goto ?? null),
  };
}

/** The URL query of `s`; `embed` says whether it is an embed's (by default: as this page is). */
export function writeState(s: AppState, embed?: boolean): string {
  const q = new URLSearchParams();
  q.set("robot", s.robot);
  if (s.robotText !== null) {
    q.set("file", s.robotFile);
    q.set("text", encodeRobotText(s.robotText));
  }
  const fail = [...s.failures.entries()].sort((a, b) => a[0] - b[0]).map(([m, k]) => `${m}:${k}`).join(",");
  // In a lesson, no failures is said (`fail=`): left out, the URL would mean the step's.
  if (fail || s.lesson) q.set("fail", fail);
  if (s.failAtS) q.set("at", String(s.failAtS));
  q.set("primitive", s.primitive);
  if (s.seed) q.set("seed", String(s.seed));
  if (s.goto) q.set("goto", `${s.goto[0]},${s.goto[1]}`);
  if (s.lesson) {
    q.set("lesson", s.lesson);
    q.set("step", String(s.step));
  }
  if (embed ?? new URLSearchParams(location.search).get("embed") === "1") q.set("embed", "1");
  return `?${q.toString()}`;
}
