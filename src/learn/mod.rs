//! Learning the gaits of a robot (method §4–§5): trials of a gait in the simulator, their fitness
//! (A3) with the hinge bar and the convergence guard, and the learning loop over the optimisers
//! of [`crate::optimize`].
//!
//! - [`trial`]: a robot run under a gait: [`simulate`], [`evaluate`], [`LiveRun`], and the
//!   physics a gait file was learned with ([`recorded_physics`], applied here for every caller)
//! - [`fitness`]: the fitness problem a swarm evaluates
//! - [`learning`]: the ask/tell learning state machine ([`Learning`]) and its driver ([`learn()`])

pub mod fitness;
pub mod learning;
pub mod trial;

pub use fitness::{
    converged, Fitness, FitnessProblem, Guard, ProblemSpec, DIVERGED_FITNESS,
    GUARD_TOLERANCE_RELATIVE, GUARD_TOLERANCE_UNITS,
};
pub use learning::{learn, BatchEvaluator, LearnConfig, LearnProgress, Learning, OptimizerChoice};
pub use trial::{
    contact_profile, evaluate, recorded_physics, simulate, Evaluation, LiveRun, SimulateRequest,
    SimulationReport,
};
