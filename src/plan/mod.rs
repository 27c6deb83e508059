//! Motion planning (method §6): the RRT and what it plans in. The RRT loop ([`rrt`]) sees a
//! problem through a trait (sampling, projection, controls, propagator, validity) and never the
//! physics engine; the CoSMO robot's problem, which simulates primitives, lives in
//! [`crate::cosmo_plan`].
//!
//! - [`rrt`]: the RRT loop (A2, A4), termination and status
//! - [`nn`]: nearest neighbours (a k-d tree) and the brute-force reference
//! - [`basic`]: the basic RRT in 2D and 3D boxes and bowls (A2)
//! - [`polygon`]: polygons, obstacle maps and their file format
//! - [`diff`]: the differential-drive robot among polygons (E2.9)
//! - [`coverage`]: the 400-cell coverage grid (method §6.4)

pub mod basic;
pub mod coverage;
pub mod diff;
pub mod map_edit;
pub mod nn;
pub mod polygon;
pub mod rrt;

pub use coverage::CoverageGrid;
pub use rrt::{
    plan, Ask, PlanStats, Problem, Request, RrtParams, Search, Space, Status, Termination, Tree,
    Vertex,
};
