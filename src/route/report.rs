//! What a route did (method §11): its plans, the primitives it walked, the walked path, the
//! detector's alarms checked against what broke, and why it ended.

use super::{Detection, World};
use crate::cpg::Primitive;
use serde::Serialize;

/// Why a route plans (again).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Why {
    /// The start.
    Start,
    /// The robot ended a primitive further than the tolerance from its planned vertex.
    Drift,
    /// The detector named a failure.
    Detection,
    /// The planned path was walked and the goal is not reached.
    PathEnded,
}

/// Where the gaits of a plan came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GaitSource {
    /// The robot's healthy gaits (it is, or thinks it is, healthy; or it has nothing better).
    Healthy,
    /// The library's gaits for the failures it was told of.
    Library,
    /// Re-learned on the move for them.
    Relearned,
}

impl Why {
    /// In words: "start", "drift", "detection", "path ended".
    pub fn name(self) -> &'static str {
        match self {
            Why::Start => "start",
            Why::Drift => "drift",
            Why::Detection => "detection",
            Why::PathEnded => "path ended",
        }
    }
}

/// One plan of a route.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct RoutePlan {
    /// Why it was planned.
    pub why: Why,
    /// Simulated time of the walk when it was planned (s).
    pub time_s: f64,
    /// Where the robot stood.
    pub from: [f64; 2],
    /// The failures the planner was told of ("3:fix").
    pub model_failures: String,
    /// Where its gaits came from.
    pub gaits: GaitSource,
    /// RRT iterations run and vertices grown.
    pub iterations: usize,
    /// Vertices of its tree.
    pub vertices: usize,
    /// Whether the tree reached the goal region (else the path goes to the vertex nearest it).
    pub reached_goal: bool,
    /// The planned path's vertices, where the robot stood first.
    pub path: Vec<[f64; 2]>,
    /// Its primitives.
    pub primitives: Vec<Primitive>,
}

/// One primitive walked.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Leg {
    /// The primitive.
    pub primitive: Primitive,
    /// The plan it belongs to (index into the report's plans).
    pub plan: usize,
    /// Walk time when it started and ended (s).
    pub start_s: f64,
    /// Walk time when it ended (s): T_prim later, or earlier at the goal or an alarm.
    pub end_s: f64,
    /// Where the robot ended it.
    pub end: [f64; 2],
    /// Where the plan put it.
    pub planned: [f64; 2],
    /// The distance between the two (units).
    pub deviation: f64,
}

/// Why a route ended without reaching its goal.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum NotReached {
    /// The planner found no vertex closer to the goal than where the robot stands.
    NoProgress {
        /// The robot's distance to the goal (units).
        distance: f64,
    },
    /// The re-plans ran out.
    Replans {
        /// The budget.
        max: usize,
    },
    /// The primitives ran out.
    Primitives {
        /// The budget.
        max: usize,
    },
    /// The walking simulation diverged.
    Diverged {
        /// What happened, in words.
        what: String,
    },
    /// The goal lies outside the planning area around the robot.
    OutOfArea,
    /// Cancelled.
    Cancelled,
}

impl std::fmt::Display for NotReached {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotReached::NoProgress { distance } => write!(
                f,
                "the planner found no way closer than {distance:.2} units from the goal"
            ),
            NotReached::Replans { max } => write!(f, "{max} re-plans did not get there"),
            NotReached::Primitives { max } => write!(f, "{max} primitives did not get there"),
            NotReached::Diverged { what } => write!(f, "the walk's simulation diverged: {what}"),
            NotReached::OutOfArea => write!(
                f,
                "the goal is outside the 100 × 100 planning area around the robot"
            ),
            NotReached::Cancelled => write!(f, "cancelled"),
        }
    }
}

/// A detector's alarm, checked against what broke.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct RouteDetection {
    /// The alarm.
    pub detection: Detection,
    /// Whether that module broke in that way.
    pub correct: bool,
    /// Seconds from the failure to the alarm (when correct).
    pub delay_s: Option<f64>,
}

/// What a route did.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct RouteReport {
    /// The robot's name.
    pub robot: String,
    /// The goal and its radius (units).
    pub goal: [f64; 2],
    /// The goal's radius.
    pub radius: f64,
    /// The world walked in.
    pub world: World,
    /// What broke in it ("3:fix") and when (s).
    pub failures: String,
    /// When it broke.
    pub fail_at_s: f64,
    /// The seed.
    pub seed: u64,
    /// Whether the robot got within the radius of the goal.
    pub reached: bool,
    /// Why not, if not.
    pub not_reached: Option<NotReached>,
    /// Walk time when it got there or gave up (s).
    pub time_s: f64,
    /// Where it ended, and its distance to the goal.
    pub end: [f64; 2],
    /// Distance from the end to the goal (units).
    pub distance: f64,
    /// Every plan, the first from the start.
    pub plans: Vec<RoutePlan>,
    /// Every primitive walked.
    pub legs: Vec<Leg>,
    /// The walked path: the robot's position every `trace_s` and at the end of every leg.
    pub walked: Vec<[f64; 2]>,
    /// The detector's alarms.
    pub detections: Vec<RouteDetection>,
}

impl RouteReport {
    /// Re-plans (every plan after the first).
    pub fn replans(&self) -> usize {
        self.plans.len().saturating_sub(1)
    }
}
