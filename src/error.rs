//! The crate's error type: one variant per boundary, each naming what went wrong and where.
//!
//! [`Error`] carries the errors of the modules below the layers that return it (robot, cpg,
//! failure, optimize, plan, sim, limits, json) and imports nothing above them. Two of the errors
//! it carries belong to upper layers, the experiment file's ([`ExperimentError`], re-exported by
//! `study`) and the recovery threshold's ([`ThresholdError`], re-exported by `recovery`): they
//! are plain data defined here, so that the modules returning [`Error`] (learn, cosmo_plan,
//! recovery, study) sit above it.

use crate::cpg::GaitError;
use crate::failure::FailureError;
use crate::optimize::OptimizeError;
use crate::robot::ParseError;
use crate::sim::BuildError;

/// A driven state machine or a file was asked for something it does not hold: a result before
/// the work finished, or an index that is not one of its own. A driver's mistake (the browser's
/// worker protocol, a caller of the library), never a user's input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RequestError {
    /// The result of unfinished work.
    #[error("{0} is not finished")]
    NotFinished(&'static str),
    /// An index that is not one of its own.
    #[error("{what} {index}: expected {expected}")]
    NoSuch {
        /// What was asked for ("unit", "vertex", "primitive").
        what: &'static str,
        /// The index given.
        index: usize,
        /// What it must be.
        expected: &'static str,
    },
    /// A call a driven state machine cannot take now.
    #[error("{call}: {why}")]
    OutOfOrder {
        /// The call ("planned", "break_now").
        call: &'static str,
        /// Why not now.
        why: &'static str,
    },
}

/// What is wrong in an experiment file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct ExperimentError {
    /// The file.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// The healthy robot's plans cover too little for a threshold (see [`crate::recovery::threshold_from_healthy`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "no recovery threshold: the healthy robot's lowest coverage, {lowest_percent:.2} %, is not \
     above twice the margin of {margin_percent} points, so a threshold that far under it would \
     count nearly any broken robot as healthy enough; give the plans a larger budget \
     (iterations, expansions, primitive seconds) or a threshold"
)]
pub struct ThresholdError {
    /// The lowest healthy coverage, percent.
    pub lowest_percent: f64,
    /// The margin under it, percentage points.
    pub margin_percent: f64,
}

/// An option that is none of its values: a primitive the robot does not have, an unknown
/// optimiser, a recovery with nothing broken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{option}: {message}")]
pub struct OptionError {
    /// The option, as the task's options type names it.
    pub option: &'static str,
    /// What is wrong with its value.
    pub message: String,
}

/// Every error the core can return.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A robot file could not be read as a robot (file, line, problem).
    #[error(transparent)]
    Parse(#[from] ParseError),
    /// A gait does not fit the robot or the CPG bounds.
    #[error(transparent)]
    Gait(#[from] GaitError),
    /// A failure specification names a module that does not exist, or is malformed.
    #[error(transparent)]
    Failure(#[from] FailureError),
    /// A simulation could not be built from the robot and parameters.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// Bytes that should be a simulation snapshot are not.
    #[error(transparent)]
    Snapshot(#[from] crate::sim::SnapshotError),
    /// An optimiser was misused or misconfigured.
    #[error(transparent)]
    Optimize(#[from] OptimizeError),
    /// An obstacle map could not be read (file, line, problem).
    #[error(transparent)]
    Map(#[from] crate::plan::polygon::MapError),
    /// A driven state machine asked out of order, or for what it does not hold.
    #[error(transparent)]
    Request(#[from] RequestError),
    /// An experiment file could not be read (file, line, problem).
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// The healthy robot's plans cover too little to set a recovery threshold.
    #[error(transparent)]
    Threshold(#[from] ThresholdError),
    /// An option that is none of its values.
    #[error(transparent)]
    Option(#[from] OptionError),
    /// A number outside its limit ([`crate::limits`]).
    #[error(transparent)]
    Limit(#[from] crate::limits::OutOfRange),
    /// A route's world (`friction=0.8,servo-gain=0.9,noise=0.02`) that does not read.
    #[error(transparent)]
    World(#[from] crate::route::WorldError),
    /// A JSON file (gait file, results, ...) is malformed or out of range (file, JSON path,
    /// problem).
    #[error(transparent)]
    Json(#[from] crate::json::JsonError),
}

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
