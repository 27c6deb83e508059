//! A plan's plain-data report (method §6.3, §6.4): the tree's vertices and edges with their
//! primitives, its coverage grid, how it ended, and the path to a goal, as the CLI writes it and
//! the browser draws it.

use crate::cpg::Primitive;
use crate::plan::{CoverageGrid, PlanStats, RrtParams, Status};
use crate::sim::SimParams;
use serde::Serialize;

/// A planned tree with everything needed to draw it, and the path to a goal.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanReport {
    /// The robot's name.
    pub robot: String,
    /// Broken modules ("3:fix,5:free").
    pub failures: String,
    /// The primitives tried, in order.
    pub primitives: Vec<Primitive>,
    /// The RRT's parameters.
    pub rrt: RrtParams,
    /// T_prim, seconds.
    pub primitive_seconds: f64,
    /// Step size (s) and solver iterations of the physics.
    pub dt_s: f64,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// The whole physics every primitive ran with (`cosmo replay` replays with it).
    pub physics: SimParams,
    /// How the plan ended.
    pub status: Status,
    /// What it did.
    pub stats: PlanStats,
    /// The planning area and its coverage grid.
    pub area: CoverageGrid,
    /// Percentage of the area's cells holding a vertex (method §6.4).
    pub coverage_percent: f64,
    /// Row-major visited flags of the grid's cells.
    pub cells: Vec<bool>,
    /// The vertices: position, parent and the primitive from it.
    pub vertices: Vec<PlanVertex>,
    /// The edges, in the order they were added.
    pub edges: Vec<PlanEdge>,
    /// The path to the goal, when one was given.
    pub path: Option<PlanPath>,
}

/// A vertex of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanVertex {
    /// Position, units.
    pub x: f64,
    /// Position, units.
    pub y: f64,
    /// The vertex it was reached from.
    pub parent: Option<usize>,
    /// The primitive that reached it.
    pub primitive: Option<Primitive>,
    /// The RRT iteration that added it.
    pub iteration: usize,
    /// Its pose hash, as 16 hex digits.
    pub pose_hash: String,
}

/// An edge of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanEdge {
    /// Parent vertex.
    pub from: usize,
    /// Child vertex.
    pub to: usize,
    /// The primitive simulated along it.
    pub primitive: Primitive,
}

/// The path to a goal: the vertex nearest it and the primitives from the root.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanPath {
    /// The goal point, units.
    pub goal: [f64; 2],
    /// The vertex nearest the goal.
    pub vertex: usize,
    /// Its position, units.
    pub end: [f64; 2],
    /// Its distance to the goal, units.
    pub distance: f64,
    /// The primitives from the root to it, in order.
    pub primitives: Vec<Primitive>,
    /// The vertices along it, root first.
    pub vertices: Vec<usize>,
}
