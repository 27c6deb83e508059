//! Optimisers behind one ask/tell interface (SPEC §5): the optimiser proposes a batch of
//! candidate vectors, the caller evaluates them however it likes (in parallel natively, farmed
//! out to Web Workers in the browser) and tells it their fitness. Optimisers maximise, own
//! their seeded generator and serialise their whole state.
//!
//! - [`pso`]: particle swarm optimisation (A1, E2.7)
//! - [`cmaes`]: CMA-ES, for comparison
//! - [`functions`]: benchmark functions (Ackley E2.8, sphere, Rastrigin)

pub mod cmaes;
pub mod functions;
pub mod pso;

pub use cmaes::{Cmaes, CmaesParams};
pub use pso::{Pso, PsoParams};

use serde::{Deserialize, Serialize};

/// The best candidate seen so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Best {
    /// The candidate vector.
    pub params: Vec<f64>,
    /// Its fitness (higher is better).
    pub fitness: f64,
}

/// What went wrong talking to an optimiser.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptimizeError {
    /// A tunable out of range.
    #[error("optimiser parameter {name} = {value} is out of range: expected {expected}")]
    InvalidParam {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// Bounds that are not a box.
    #[error("bad search bounds: {0}")]
    Bounds(String),
    /// A vector or batch of the wrong size.
    #[error("expected {expected} values, got {found}")]
    Dimension {
        /// Expected count.
        expected: usize,
        /// Count given.
        found: usize,
    },
    /// `ask` twice without a `tell` in between.
    #[error("ask called again before the last batch was told")]
    AskedTwice,
    /// `tell` without a batch asked for.
    #[error("tell called without a batch asked for")]
    TellWithoutAsk,
}

/// An ask/tell optimiser that maximises.
pub trait Optimizer {
    /// The next batch of candidates to evaluate.
    fn ask(&mut self) -> Result<&[Vec<f64>], OptimizeError>;
    /// The fitness of each candidate of the last batch, in order (NaN counts as the worst).
    fn tell(&mut self, fitness: &[f64]) -> Result<(), OptimizeError>;
    /// The best candidate so far.
    fn best(&self) -> Option<&Best>;
    /// Batches told so far.
    fn iteration(&self) -> usize;
    /// Length of a candidate vector.
    fn dimension(&self) -> usize;
}
