//! Optimisers behind one ask/tell interface (method §5): the optimiser proposes a batch of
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

/// The ask/tell bookkeeping every optimiser shares: the search box, whether a batch is out, the
/// best candidate so far and the count of batches told. The optimisers keep their own state
/// beside it and call it from their `ask` and `tell`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct AskTell {
    lower: Vec<f64>,
    upper: Vec<f64>,
    best: Option<Best>,
    iteration: usize,
    /// True between an `ask` and its `tell`.
    asked: bool,
}

/// Not-a-number (a failed evaluation) is the worst score, never a best.
fn sane(f: f64) -> f64 {
    if f.is_nan() {
        f64::NEG_INFINITY
    } else {
        f
    }
}

impl AskTell {
    /// A search over the box [lower, upper]: at least one dimension, finite bounds, lower ≤
    /// upper (lower < upper with `positive_width`).
    pub(crate) fn new(
        lower: Vec<f64>,
        upper: Vec<f64>,
        positive_width: bool,
    ) -> Result<AskTell, OptimizeError> {
        if lower.is_empty() || lower.len() != upper.len() {
            return Err(OptimizeError::Bounds(format!(
                "{} lower and {} upper bounds: expected the same number, at least one",
                lower.len(),
                upper.len()
            )));
        }
        let ok = |i: usize| {
            lower[i].is_finite()
                && upper[i].is_finite()
                && if positive_width {
                    lower[i] < upper[i]
                } else {
                    lower[i] <= upper[i]
                }
        };
        if let Some(i) = (0..lower.len()).find(|&i| !ok(i)) {
            return Err(OptimizeError::Bounds(format!(
                "dimension {i}: [{}, {}] is not a finite interval{}",
                lower[i],
                upper[i],
                if positive_width {
                    " of positive width"
                } else {
                    ""
                }
            )));
        }
        Ok(AskTell {
            lower,
            upper,
            best: None,
            iteration: 0,
            asked: false,
        })
    }

    pub(crate) fn lower(&self) -> &[f64] {
        &self.lower
    }

    pub(crate) fn upper(&self) -> &[f64] {
        &self.upper
    }

    pub(crate) fn dimension(&self) -> usize {
        self.lower.len()
    }

    pub(crate) fn best(&self) -> Option<&Best> {
        self.best.as_ref()
    }

    pub(crate) fn iteration(&self) -> usize {
        self.iteration
    }

    /// Warm start: `x` clamped to the box becomes the best so far, with `fitness`; returns it.
    pub(crate) fn warm_start(&mut self, x: &[f64], fitness: f64) -> Result<&Best, OptimizeError> {
        if x.len() != self.lower.len() {
            return Err(OptimizeError::Dimension {
                expected: self.lower.len(),
                found: x.len(),
            });
        }
        let params = (0..x.len())
            .map(|d| x[d].clamp(self.lower[d], self.upper[d]))
            .collect();
        Ok(self.best.insert(Best {
            params,
            fitness: sane(fitness),
        }))
    }

    /// A batch goes out.
    pub(crate) fn ask(&mut self) -> Result<(), OptimizeError> {
        if self.asked {
            return Err(OptimizeError::AskedTwice);
        }
        self.asked = true;
        Ok(())
    }

    /// The batch that went out comes back scored: check it, track the best (the first of
    /// equals wins) and count the batch. Returns the scores with NaN as −∞.
    pub(crate) fn tell(
        &mut self,
        batch: &[Vec<f64>],
        fitness: &[f64],
    ) -> Result<Vec<f64>, OptimizeError> {
        if !self.asked {
            return Err(OptimizeError::TellWithoutAsk);
        }
        if fitness.len() != batch.len() {
            return Err(OptimizeError::Dimension {
                expected: batch.len(),
                found: fitness.len(),
            });
        }
        let scores: Vec<f64> = fitness.iter().map(|&f| sane(f)).collect();
        for (x, &f) in batch.iter().zip(&scores) {
            if self.best.as_ref().is_none_or(|b| f > b.fitness) {
                self.best = Some(Best {
                    params: x.clone(),
                    fitness: f,
                });
            }
        }
        self.asked = false;
        self.iteration += 1;
        Ok(scores)
    }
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
