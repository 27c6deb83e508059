//! CoSMO Lab's core: simulation, learning, planning and recovery of CoSMO modular robots.
//! docs/method.md is the method (its sections and the thesis's A/E labels are what the
//! "method §N", "A4", "E2.1" citations in the code point at); this crate has no IO and no
//! platform code. Its modules, from the bottom up (a module uses only those above it in this
//! list, never one below):
//!
//! - [`limits`], [`json`], [`fnv`]: the one table of input limits; strict JSON reading with
//!   paths; the fixed hash of trajectories and keys
//! - [`robot`]: robot descriptions and the robot file format (method §2–§3)
//! - [`cpg`]: the CPG of E2.1, gaits, motion primitives and gait files (method §4)
//! - [`failure`]: joint failures and the failure space (method §7)
//! - [`optimize`]: ask/tell optimisers (PSO, A1; CMA-ES) and benchmark functions (method §5)
//! - [`plan`]: motion planning that knows no physics: the RRT (A2), the differential-drive robot
//!   (E2.9), polygons, coverage (method §6)
//! - [`sim`]: the physics simulation (the only module that touches rapier)
//! - [`Error`]: the crate's error, one variant per boundary of the modules above
//! - [`learn`]: trials of a gait, their fitness (A3) and the learning loop (method §4–§5)
//! - [`cosmo_plan`]: the CoSMO robot's planning problem (A4), plan files and replay (method §6.3)
//! - [`recovery`]: recovery from failures (A5, method §8): the procedure, detaching, and the
//!   recovery run over the real planner and learner
//! - [`study`]: failure experiments: files, runs as units, shards, merge, CSV (method §9)
//! - [`options`]: the options of each task as the bindings take them
//! - [`assets`]: the shipped robots, gaits, maps and experiments
//! - [`demo`]: the teaching demos as plain data (the bindings' demos page alone uses them)
//!
//! The CLI (src/bin/cosmo) and the WebAssembly bindings (`wasm`) are thin adapters over these.

#![warn(missing_docs)]

pub mod assets;
pub mod cosmo_plan;
pub mod cpg;
pub mod demo;
mod error;
pub mod failure;
pub mod fnv;
#[doc(hidden)]
pub mod fuzz;
pub mod json;
pub mod learn;
pub mod limits;
pub mod optimize;
pub mod options;
pub mod plan;
pub mod recovery;
pub mod robot;
pub mod route;
pub mod sim;
pub mod study;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{Error, OptionError, RequestError, Result};
