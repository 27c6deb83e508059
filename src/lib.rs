//! CoSMO Lab's core: simulation, control and (later) learning and planning of CoSMO modular
//! robots. docs/method.md is the method (its sections and the thesis's A/E labels are what the
//! "method §N", "A4", "E2.1" citations in the code point at); this crate has no IO and no
//! platform code.
//!
//! - [`robot`]: robot descriptions and the robot file format (method §2–§3)
//! - [`cpg`]: the CPG of E2.1, gaits and motion primitives (method §4)
//! - [`failure`]: joint failures (method §7)
//! - [`sim`]: the physics simulation (the only module that touches rapier)
//! - [`optimize`]: ask/tell optimisers (PSO, A1) and benchmark functions (method §5)
//! - [`plan`]: motion planning: the RRT (A2, A4), the differential-drive robot (E2.9), coverage
//! - [`recovery`]: recovering from failures: detaching broken modules (A5 step 3)
//! - [`experiment`]: the facade the CLI and the WebAssembly bindings drive

#![warn(missing_docs)]

pub mod cpg;
mod error;
pub mod experiment;
pub mod failure;
#[doc(hidden)]
pub mod fuzz;
pub mod json;
pub mod limits;
pub mod optimize;
pub mod plan;
pub mod recovery;
pub mod robot;
pub mod sim;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{Error, RequestError, Result};
