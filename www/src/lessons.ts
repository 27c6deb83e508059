// Lessons for course pages: a sequence of steps, each a state of the app a teacher can link to
// or embed (?lesson=NAME&step=N, with the step's robot, failures and primitive in the same
// link), with a caption in plain words. A step may fill a panel's fields with a budget that
// shows its point in a minute or so on a laptop, and point at the panel to use.
import type { Primitive } from "./protocol";

export interface LessonStep {
  title: string;
  caption: string;
  /** The caption in an embed, where it differs: an embed shows the view and its overlay only. */
  embedCaption?: string;
  robot: string;
  failures: [number, "fix" | "free"][];
  primitive: Primitive;
  /** The panel the step is about (scrolled to and marked). */
  panel?: string;
  /** Field values the step sets (element id → value). */
  fields?: Record<string, number>;
  /** A goal the robot walks to when the step opens (the Go to panel). */
  goto?: [number, number];
}

export interface Lesson {
  title: string;
  steps: LessonStep[];
}

/** A plan small enough for a lesson and large enough to compare coverages: about half a minute
 * in a tab on two cores, estimated from first-look's measured rate (its 5 plans of 15 × 3 × 4 s
 * took 68 s; not timed itself). */
const PLAN: Record<string, number> = { "plan-iterations": 40, "plan-expansions": 3, "plan-seconds": 4, "plan-seed": 0 };

export const LESSONS: Record<string, Lesson> = {
  cross: {
    title: "The cross, from healthy to recovered",
    steps: [
      {
        title: "Watch the cross walk",
        caption:
          "Nine CoSMO modules docked into a cross. Each is a cube with one motorised hinge; every hinge swings in a rhythm of its own (a gait), and together they carry the robot forward. Drag to look around; the numbers over the modules are the ones the robot file gives them.",
        robot: "cross",
        failures: [],
        primitive: "forward",
      },
      {
        title: "Other primitives",
        caption:
          "A primitive is the gait for one motion. The same cross turns its rhythms to go left: try the ↑ ↓ ← → buttons at the top of the page (or the arrow keys) for forward, backward, left and right.",
        embedCaption:
          "A primitive is the gait for one motion. The same cross turns its rhythms to go left: try the ↑ ↓ ← → buttons over the view, or the arrow keys, for forward, backward, left and right.",
        robot: "cross",
        failures: [],
        primitive: "left",
      },
      {
        title: "Break its centre",
        caption:
          "The centre module's hinge is stuck (a fix-joint failure: red in the view, hatched in the module list). Its four arms still swing, but the body no longer bends in the middle: see how much less it gets forward now.",
        embedCaption:
          "The centre module's hinge is stuck (a fix-joint failure: red, its label says so). Its four arms still swing, but the body no longer bends in the middle: see how much less it gets forward now.",
        robot: "cross",
        failures: [[0, "fix"]],
        primitive: "forward",
        panel: "failures-panel",
      },
      {
        title: "A limp arm",
        caption:
          "Now the healthy centre and a limp tip of the front arm (a free-joint failure: amber in the view, dotted in the module list): its motor gives no torque and it swings where the others push it. A limp tip costs the cross far less than a stuck centre.",
        embedCaption:
          "Now the healthy centre and a limp tip of the front arm (a free-joint failure: amber, its label says so): its motor gives no torque and it swings where the others push it. A limp tip costs the cross far less than a stuck centre.",
        robot: "cross",
        failures: [[2, "free"]],
        primitive: "forward",
        panel: "failures-panel",
      },
      {
        title: "How far can it get? Plan",
        caption:
          "The planner chains primitives into a tree of places the robot can reach (a rapidly-exploring random tree). Press plan: coverage is the share of the floor around the robot that the tree reaches. Note the healthy cross's coverage.",
        embedCaption:
          "The planner chains primitives into a tree of places the robot can reach (a rapidly-exploring random tree); coverage is the share of the floor around the robot that the tree reaches. To plan, open this step in CoSMO Lab (the link above), where its plan is ready to run.",
        robot: "cross",
        failures: [],
        primitive: "forward",
        panel: "plan",
        fields: PLAN,
      },
      {
        title: "Plan the broken cross",
        caption:
          "The same plan, with the centre stuck. Press plan: its status sets its coverage beside the healthy cross's from the last step (at the same budget), and that drop is what a failure costs the robot.",
        embedCaption:
          "The same plan, with the centre stuck: its coverage drops, and that drop is what a failure costs the robot. To plan it, open this step in CoSMO Lab (the link above).",
        robot: "cross",
        failures: [[0, "fix"]],
        primitive: "forward",
        panel: "plan",
        fields: PLAN,
      },
      {
        title: "Let it recover",
        caption:
          "Recovery tries, in turn: plan as it is; re-learn every gait for the broken body while coverage rises; then detach the broken module (here a healthy one moves into the centre's place) and re-learn again, until coverage reaches a threshold a little under the healthy robot's. Press recover and watch the timeline and its phases: the panel says what it costs before it starts, and the healthy plan you made in step 5 (in this tab) is not run again.",
        embedCaption:
          "Recovery tries, in turn: plan as it is; re-learn every gait for the broken body while coverage rises; then detach the broken module (here a healthy one moves into the centre's place) and re-learn again, until coverage reaches a threshold a little under the healthy robot's. To run it, open this step in CoSMO Lab (the link above).",
        robot: "cross",
        failures: [[0, "fix"]],
        primitive: "forward",
        panel: "recover",
        fields: { "rec-iterations": 40, "rec-expansions": 3, "rec-seconds": 4, "rec-learn": 2, "rec-particles": 4, "rec-rounds": 1, "rec-seed": 0 },
      },
      {
        title: "Break it on the way",
        caption:
          "Now the cross walks to a goal, the pink ring 10 units ahead: it plans a path (the tree grows, the path lights up), walks it on a floor a little unlike its model, and plans again where it drifts. While it walks, click a module to break it: the robot is not told. It watches only what each servo reports (where it was sent, where it is, how hard it pushes), names the broken module within a second or two, and plans again for its broken self. The hinge plot marks the break and the alarm; press go to… and click the ground for another goal.",
        embedCaption:
          "Now the cross walks to a goal, the pink ring 10 units ahead, and plans again where it drifts. While it walks, click a module to break it: the robot is not told, notices from its servos alone within a second or two, says so here, and plans again for its broken self.",
        robot: "cross",
        failures: [],
        primitive: "forward",
        panel: "goto",
        fields: { "goto-iterations": 30, "goto-expansions": 3, "goto-seconds": 5, "goto-radius": 2, "goto-seed": 0 },
        goto: [10, 0],
      },
      {
        title: "What the experiments found",
        caption:
          "The failure experiments run every case many times. The results page opens with what they found for the cross, the dog and the s-shape: which failures each robot copes with, and whether keeping or detaching broken modules does better.",
        robot: "cross",
        failures: [[0, "fix"]],
        primitive: "forward",
      },
    ],
  },
};

/** Step `n` (1-based, clamped to the last) of the lesson called `name`, if there is such a lesson. */
export function lessonStep(name: string | null, n: number): { lesson: Lesson; step: LessonStep; n: number } | undefined {
  if (name === null || !Object.hasOwn(LESSONS, name)) return undefined;
  const lesson = LESSONS[name];
  const k = Math.max(1, Math.min(n, lesson.steps.length));
  return { lesson, step: lesson.steps[k - 1], n: k };
}
